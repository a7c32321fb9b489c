# Golden-file tests of the printers: `symdyn text` and `symdyn latex` of every
# lecture example must reproduce tests/golden/<example>.{txt,tex} exactly.
include(${CMAKE_CURRENT_SOURCE_DIR}/tests/lecture.cmake)
foreach(ex ${SYMDYN_LECTURE_EXAMPLES})
  foreach(mode text latex)
    if(mode STREQUAL "text")
      set(ext txt)
    else()
      set(ext tex)
    endif()
    add_test(NAME golden_${mode}_${ex}
      COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:symdyn_cli> -DMODE=${mode}
        -DMODEL=examples/lecture/${ex}.sdm
        -DGOLDEN=${CMAKE_CURRENT_SOURCE_DIR}/tests/golden/${ex}.${ext}
        -DACTUAL=${CMAKE_CURRENT_BINARY_DIR}/golden_${ex}.${ext}
        -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/golden_check.cmake
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  endforeach()
endforeach()

# The standalone LaTeX of every lecture example must compile with pdflatex;
# where pdflatex is not installed the test reports itself skipped.
find_program(SYMDYN_PDFLATEX pdflatex)
add_test(NAME latex_standalone_compiles
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tests/latex_compile.sh $<TARGET_FILE:symdyn_cli>
    "${SYMDYN_PDFLATEX}" ${CMAKE_CURRENT_BINARY_DIR}/latex_compile
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(latex_standalone_compiles PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# The lecture examples, read once from examples/lecture/examples.txt (the one
# list; tests/fixture.h reads it for the C tests).  Included by the other
# tests/*.cmake parts that loop over the examples: SYMDYN_LECTURE_EXAMPLES
# holds the names, SYMDYN_LECTURE_MODELS the full paths.
if(NOT DEFINED SYMDYN_LECTURE_EXAMPLES)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
    ${CMAKE_CURRENT_SOURCE_DIR}/examples/lecture/examples.txt)
  file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/examples/lecture/examples.txt _lect_lines
    REGEX "^[A-Za-z0-9_]+$")
  set(SYMDYN_LECTURE_EXAMPLES ${_lect_lines})
  set(SYMDYN_LECTURE_MODELS)
  foreach(ex ${SYMDYN_LECTURE_EXAMPLES})
    list(APPEND SYMDYN_LECTURE_MODELS ${CMAKE_CURRENT_SOURCE_DIR}/examples/lecture/${ex}.sdm)
  endforeach()
endif()

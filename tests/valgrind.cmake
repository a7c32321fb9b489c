# tests/valgrind.cmake -- `ctest -L valgrind`: the CLI under valgrind memcheck
# over the examples (scripts/valgrind.sh).  Not added when valgrind is missing
# or in a sanitizer build (ASan and valgrind do not mix); the script also
# returns 77 (skipped) if valgrind disappears.  Quick mode (`c` per model):
# the full run is `scripts/valgrind.sh build/symdyn` by hand.
find_program(SYMDYN_VALGRIND valgrind)
if(SYMDYN_VALGRIND AND TARGET symdyn_cli AND NOT SYMDYN_SANITIZE AND NOT SYMDYN_FUZZ)
  add_test(NAME valgrind_cli
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/scripts/valgrind.sh $<TARGET_FILE:symdyn_cli>
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(valgrind_cli PROPERTIES LABELS valgrind SKIP_RETURN_CODE 77
    TIMEOUT 600 ENVIRONMENT "VALGRIND_QUICK=1")
endif()

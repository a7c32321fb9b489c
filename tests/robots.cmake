# tests/robots.cmake -- the numeric oracle (tests/oracle.c) and the seeded
# robot generator (tests/gen_robot.c) are linked into test_robots; they are
# test code, never part of the library.  gen_robot is the generator as a
# program (tests/gen_robot.h), built with the tests but not a test.
if(TARGET test_robots)
  target_sources(test_robots PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests/oracle.c
    ${CMAKE_CURRENT_SOURCE_DIR}/tests/gen_robot.c)
endif()
# test_composite checks the recursive M and C on the generated robots too.
if(TARGET test_composite)
  target_sources(test_composite PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests/gen_robot.c)
endif()
# test_rnea_deriv checks the recursive derivatives on them.
if(TARGET test_rnea_deriv)
  target_sources(test_rnea_deriv PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests/gen_robot.c)
endif()
# test_statics checks G from the subtrees' first moments on them.
if(TARGET test_statics)
  target_sources(test_statics PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests/gen_robot.c)
endif()
add_executable(gen_robot ${CMAKE_CURRENT_SOURCE_DIR}/tests/gen_robot.c)
target_compile_definitions(gen_robot PRIVATE GEN_ROBOT_MAIN)
target_link_libraries(gen_robot PRIVATE symdyn_flags)

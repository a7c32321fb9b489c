# tests/ident.cmake -- test_ident compares the regressor with the numeric
# oracle (tests/oracle.c, test code only).
if(TARGET test_ident)
  target_sources(test_ident PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests/oracle.c)
endif()
if(TARGET test_kinematics)
  target_sources(test_kinematics PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests/oracle.c)
endif()

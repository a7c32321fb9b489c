# tests/robots.cmake -- the numeric oracle (tests/oracle.c) is linked into
# test_robots; it is test code, never part of the library.
if(TARGET test_robots)
  target_sources(test_robots PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests/oracle.c)
endif()

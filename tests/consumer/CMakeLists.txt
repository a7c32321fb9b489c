# A separate project that uses an installed symdyn through find_package only
# (tests/packaging.cmake configures it against a temporary prefix).
cmake_minimum_required(VERSION 3.20)
project(symdyn_consumer LANGUAGES C)
find_package(symdyn 0.2 CONFIG REQUIRED)
add_executable(app app.c)
target_link_libraries(app PRIVATE symdyn::symdyn)
if(TARGET symdyn::shared)
  add_executable(app_shared app.c)
  target_link_libraries(app_shared PRIVATE symdyn::shared)
endif()

# A project that vendors symdyn with add_subdirectory: symdyn::symdyn and
# symdyn_generate() must be available exactly as with find_package.
cmake_minimum_required(VERSION 3.20)
project(symdyn_subdir_consumer LANGUAGES C)
add_subdirectory(${SYMDYN_SOURCE} symdyn)
foreach(t symdyn::symdyn symdyn::cli)
  if(NOT TARGET ${t})
    message(FATAL_ERROR "add_subdirectory(symdyn) does not define ${t}")
  endif()
endforeach()
if(NOT COMMAND symdyn_generate)
  message(FATAL_ERROR "add_subdirectory(symdyn) does not define symdyn_generate()")
endif()
add_executable(app ${CMAKE_CURRENT_SOURCE_DIR}/../consumer/app.c)
target_link_libraries(app PRIVATE symdyn::symdyn)
symdyn_generate(TARGET app MODEL ${CMAKE_CURRENT_SOURCE_DIR}/../consumer_generate/pendulum.sdm
  PREFIX robot)

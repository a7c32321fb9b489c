cmake_minimum_required(VERSION 3.20)
project(symdyn VERSION 0.1.0 LANGUAGES C)

# Library C11, no external packages: the C compiler, libc and libm only.
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(SYMDYN_WERROR "Treat warnings as errors" ON)
option(SYMDYN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SYMDYN_FUZZ "Build the libFuzzer harnesses (clang only)" OFF)
option(SYMDYN_BUILD_TESTS "Build the test suite" ON)

include(GNUInstallDirs)

# Warnings and sanitizers are attached to our own targets only, never globally.
add_library(symdyn_flags INTERFACE)
target_compile_options(symdyn_flags INTERFACE -Wall -Wextra -Wshadow -Wstrict-prototypes
  -Wmissing-prototypes -Wpointer-arith -Wformat=2)
if(SYMDYN_WERROR)
  target_compile_options(symdyn_flags INTERFACE -Werror)
endif()
if(SYMDYN_SANITIZE)
  target_compile_options(symdyn_flags INTERFACE -fsanitize=address,undefined
    -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(symdyn_flags INTERFACE -fsanitize=address,undefined)
endif()

file(GLOB SYMDYN_LIB_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/expr/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/lagrange/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/codegen/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/import/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/ident/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/kinematics/*.c)

# The sources are compiled once (position independent, hidden visibility so
# that only SD_API symbols are exported) and archived into the static library
# and linked into the shared one.  On Windows SD_API differs between the two
# (dllexport), so there they are compiled separately.
option(SYMDYN_BUILD_SHARED "Also build the shared library (libsymdyn.so)" ON)
function(symdyn_setup_lib_target tgt)
  target_include_directories(${tgt} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  set_target_properties(${tgt} PROPERTIES C_VISIBILITY_PRESET hidden
    POSITION_INDEPENDENT_CODE ON)
endfunction()

add_library(symdyn_objects OBJECT ${SYMDYN_LIB_SOURCES})
symdyn_setup_lib_target(symdyn_objects)
target_link_libraries(symdyn_objects PRIVATE symdyn_flags)

add_library(symdyn STATIC $<TARGET_OBJECTS:symdyn_objects>)
symdyn_setup_lib_target(symdyn)
target_link_libraries(symdyn PRIVATE $<BUILD_INTERFACE:symdyn_flags> PUBLIC m)
add_library(symdyn::symdyn ALIAS symdyn)

if(SYMDYN_BUILD_SHARED)
  if(WIN32)
    add_library(symdyn_shared SHARED ${SYMDYN_LIB_SOURCES})
  else()
    add_library(symdyn_shared SHARED $<TARGET_OBJECTS:symdyn_objects>)
  endif()
  symdyn_setup_lib_target(symdyn_shared)
  target_compile_definitions(symdyn_shared PRIVATE SYMDYN_SHARED_BUILD)
  target_link_libraries(symdyn_shared PRIVATE $<BUILD_INTERFACE:symdyn_flags> PUBLIC m)
  set_target_properties(symdyn_shared PROPERTIES OUTPUT_NAME symdyn EXPORT_NAME shared
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  add_library(symdyn::shared ALIAS symdyn_shared)
endif()

file(GLOB SYMDYN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.c)
if(SYMDYN_CLI_SOURCES)
  add_executable(symdyn_cli ${SYMDYN_CLI_SOURCES})
  set_target_properties(symdyn_cli PROPERTIES OUTPUT_NAME symdyn EXPORT_NAME cli)
  add_executable(symdyn::cli ALIAS symdyn_cli)
  target_include_directories(symdyn_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(symdyn_cli PRIVATE symdyn symdyn_flags)
endif()

# Extra build logic of each module (packaging, fuzzing, benchmarks) lives in
# cmake/*.cmake so that modules do not edit each other's build code.
file(GLOB SYMDYN_CMAKE_PARTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/part_*.cmake)
foreach(part ${SYMDYN_CMAKE_PARTS})
  include(${part})
endforeach()

if(SYMDYN_BUILD_TESTS)
  enable_testing()
  # One executable per tests/test_*.c, each a ctest test run from the source
  # tree root so that it finds examples/ and ../shared.
  file(GLOB SYMDYN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.c)
  foreach(src ${SYMDYN_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
      ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    target_link_libraries(${name} PRIVATE symdyn symdyn_flags m)
    add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    set_tests_properties(${name} PROPERTIES TIMEOUT 300
      ENVIRONMENT "SYMDYN_CLI=$<TARGET_FILE:symdyn_cli>;SYMDYN_BUILD_DIR=${CMAKE_CURRENT_BINARY_DIR}")
  endforeach()
  # Tests with build steps of their own (generated headers, CLI runs).
  file(GLOB SYMDYN_TEST_PARTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.cmake)
  foreach(part ${SYMDYN_TEST_PARTS})
    include(${part})
  endforeach()
endif()

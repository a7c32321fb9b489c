cmake_minimum_required(VERSION 3.20)
# The version is written once, in include/symdyn/version.h.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/include/symdyn/version.h _sd_version_lines
  REGEX "^#define SD_VERSION_(MAJOR|MINOR|PATCH) +[0-9]+")
foreach(_part MAJOR MINOR PATCH)
  string(REGEX REPLACE ".*#define SD_VERSION_${_part} +([0-9]+).*" "\\1" _sd_${_part}
    "${_sd_version_lines}")
endforeach()
project(symdyn VERSION ${_sd_MAJOR}.${_sd_MINOR}.${_sd_PATCH} LANGUAGES C)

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
# A cross build (a firmware project that add_subdirectory's symdyn with its
# toolchain file) runs the generator on the build machine and compiles the
# library for the target only if something links it (cmake/part_hosttool.cmake,
# docs/firmware.md); tests and the shared library are host things.
if(CMAKE_CROSSCOMPILING)
  set(_symdyn_host_default OFF)
else()
  set(_symdyn_host_default ON)
endif()
option(SYMDYN_BUILD_TESTS "Build the test suite" ${_symdyn_host_default})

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

# The library is a straight line of layers (docs/architecture.md), each
# depending only on the ones before it:
#
#   expr -> lower -> lagrange -> import -> sim -> control -> teach -> ident
#        -> kinematics -> codegen
#   (-> cli, outside the library)
#
# The emitters (codegen) sit on top: the header's optional functions
# (derivatives, frame poses, the regressor) are built from what the layers
# below derive.
#
# Each layer is one object library whose include path holds the public
# headers, its own src/<layer>/ headers, and only the internal headers that
# the layers below export (SYMDYN_EXPORTS_<layer>): an include of a higher
# layer's header, or of a lower layer's private one, does not compile.  The
# include paths are made of links in the build tree, so sources keep writing
# #include "expr/ptrmap.h".
set(SYMDYN_LAYERS expr lower lagrange import sim control teach ident kinematics codegen)
set(SYMDYN_EXPORTS_expr access.h ptrmap.h numfmt.h readfile.h diag.h rational.h intpow.h workform.h
  print_opts.h)
set(SYMDYN_EXPORTS_lower lower.h)
set(SYMDYN_EXPORTS_lagrange model_build.h energy_parts.h rnea_deriv.h)
set(SYMDYN_EXPORTS_import)
set(SYMDYN_EXPORTS_codegen)
set(SYMDYN_EXPORTS_sim tape.h values.h)
set(SYMDYN_EXPORTS_control)
set(SYMDYN_EXPORTS_teach)
set(SYMDYN_EXPORTS_ident ident_internal.h)
set(SYMDYN_EXPORTS_kinematics)
# The regressor and the kinematics are derivations over the model's layout
# and its frame poses, like derive.c, so these two layers alone also see
# lagrange's private headers (docs/architecture.md, "Friends").
set(SYMDYN_FRIENDS_ident lagrange/model_internal.h lagrange/frame_pose.h lagrange/frames.h)
set(SYMDYN_FRIENDS_kinematics lagrange/model_internal.h lagrange/frame_pose.h)

set(SYMDYN_LIB_SOURCES)
set(SYMDYN_LAYER_TARGETS)
set(_below)
foreach(layer ${SYMDYN_LAYERS})
  set(_inc ${CMAKE_CURRENT_BINARY_DIR}/layers/${layer})
  file(REMOVE_RECURSE ${_inc})
  file(MAKE_DIRECTORY ${_inc})
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/src/${layer} ${_inc}/${layer} SYMBOLIC COPY_ON_ERROR)
  foreach(lower ${_below})
    file(MAKE_DIRECTORY ${_inc}/${lower})
    foreach(h ${SYMDYN_EXPORTS_${lower}})
      file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/src/${lower}/${h} ${_inc}/${lower}/${h}
        SYMBOLIC COPY_ON_ERROR)
    endforeach()
  endforeach()
  foreach(h ${SYMDYN_FRIENDS_${layer}})
    get_filename_component(_dir ${h} DIRECTORY)
    file(MAKE_DIRECTORY ${_inc}/${_dir})
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/src/${h} ${_inc}/${h} SYMBOLIC COPY_ON_ERROR)
  endforeach()
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${layer}/*.c)
  list(APPEND SYMDYN_LIB_SOURCES ${_src})
  add_library(symdyn_${layer} OBJECT ${_src})
  target_include_directories(symdyn_${layer} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${_inc})
  set_target_properties(symdyn_${layer} PROPERTIES C_VISIBILITY_PRESET hidden
    POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(symdyn_${layer} PRIVATE symdyn_flags)
  list(APPEND SYMDYN_LAYER_TARGETS symdyn_${layer})
  list(APPEND _below ${layer})
endforeach()
set(SYMDYN_LAYER_OBJECTS)
foreach(t ${SYMDYN_LAYER_TARGETS})
  list(APPEND SYMDYN_LAYER_OBJECTS $<TARGET_OBJECTS:${t}>)
endforeach()

# The layers' objects are compiled once (position independent, hidden
# visibility so that only SD_API symbols are exported) and archived into the
# static library and linked into the shared one.  On Windows SD_API differs
# between the two (dllexport), so there the shared library compiles the
# sources again (with the whole of src/ on its path: the layering is
# enforced by the object libraries).
option(SYMDYN_BUILD_SHARED "Also build the shared library (libsymdyn.so)" ${_symdyn_host_default})
function(symdyn_setup_lib_target tgt)
  target_include_directories(${tgt} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(${tgt} PROPERTIES C_VISIBILITY_PRESET hidden
    POSITION_INDEPENDENT_CODE ON)
endfunction()

if(CMAKE_CROSSCOMPILING)
  set_target_properties(${SYMDYN_LAYER_TARGETS} PROPERTIES EXCLUDE_FROM_ALL ON)
endif()
add_library(symdyn STATIC ${SYMDYN_LAYER_OBJECTS})
if(CMAKE_CROSSCOMPILING)
  set_target_properties(symdyn PROPERTIES EXCLUDE_FROM_ALL ON)
endif()
symdyn_setup_lib_target(symdyn)
target_link_libraries(symdyn PRIVATE $<BUILD_INTERFACE:symdyn_flags> PUBLIC m)
add_library(symdyn::symdyn ALIAS symdyn)

if(SYMDYN_BUILD_SHARED)
  if(WIN32)
    add_library(symdyn_shared SHARED ${SYMDYN_LIB_SOURCES})
    target_include_directories(symdyn_shared PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  else()
    add_library(symdyn_shared SHARED ${SYMDYN_LAYER_OBJECTS})
  endif()
  symdyn_setup_lib_target(symdyn_shared)
  target_compile_definitions(symdyn_shared PRIVATE SYMDYN_SHARED_BUILD)
  target_link_libraries(symdyn_shared PRIVATE $<BUILD_INTERFACE:symdyn_flags> PUBLIC m)
  # Before 1.0 a minor version may break the ABI (0.2 did: sd_identify_result
  # grew a field, signatures changed), so the soname carries it: libsymdyn.so.0.2.
  if(PROJECT_VERSION_MAJOR EQUAL 0)
    set(_symdyn_soversion ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  else()
    set(_symdyn_soversion ${PROJECT_VERSION_MAJOR})
  endif()
  set_target_properties(symdyn_shared PROPERTIES OUTPUT_NAME symdyn EXPORT_NAME shared
    VERSION ${PROJECT_VERSION} SOVERSION ${_symdyn_soversion})
  add_library(symdyn::shared ALIAS symdyn_shared)
endif()

file(GLOB SYMDYN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.c)
# The tool runs where the build runs: in a cross build symdyn::cli is a host
# executable instead (cmake/part_hosttool.cmake).
if(SYMDYN_CLI_SOURCES AND NOT CMAKE_CROSSCOMPILING)
  add_executable(symdyn_cli ${SYMDYN_CLI_SOURCES})
  set_target_properties(symdyn_cli PROPERTIES OUTPUT_NAME symdyn EXPORT_NAME cli)
  add_executable(symdyn::cli ALIAS symdyn_cli)
  # The CLI sees the public headers only (through symdyn).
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
  # The sanitizers make the symbolic tests several times slower, and on a
  # shared machine test_fault_injection passed its 300 s of wall time.
  set(_symdyn_test_timeout 300)
  if(SYMDYN_SANITIZE)
    set(_symdyn_test_timeout 900)
  endif()
  foreach(src ${SYMDYN_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
      ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    target_link_libraries(${name} PRIVATE symdyn symdyn_flags m)
    add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    set_tests_properties(${name} PROPERTIES TIMEOUT ${_symdyn_test_timeout}
      ENVIRONMENT "SYMDYN_CLI=$<TARGET_FILE:symdyn_cli>;SYMDYN_BUILD_DIR=${CMAKE_CURRENT_BINARY_DIR}")
  endforeach()
  # A test that reports itself skipped (exit 77, SKIP_RETURN_CODE) because
  # a tool it needs is missing here (the cross compiler, QEMU).
  find_program(SYMDYN_SH sh)
  function(symdyn_skip_test name why)
    if(SYMDYN_SH)
      add_test(NAME ${name} COMMAND ${SYMDYN_SH} -c "echo 'skipped: ${why}'; exit 77")
      set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
    else()
      add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -E echo "skipped: ${why}")
      set_tests_properties(${name} PROPERTIES SKIP_REGULAR_EXPRESSION "skipped: ")
    endif()
  endfunction()
  # Tests with build steps of their own (generated headers, CLI runs).
  file(GLOB SYMDYN_TEST_PARTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.cmake)
  foreach(part ${SYMDYN_TEST_PARTS})
    include(${part})
  endforeach()
endif()

# part_packaging.cmake -- install rules, the CMake package (symdynConfig.cmake,
# symdynConfigVersion.cmake, exported targets symdyn::symdyn, symdyn::shared,
# symdyn::cli), the pkg-config file and the symdyn_generate() helper.
include(CMakePackageConfigHelpers)

set(SYMDYN_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/symdyn"
  CACHE STRING "Where symdynConfig.cmake is installed (relative to the prefix)")

# The source build gets symdyn_generate() too (add_subdirectory users and our
# own tests); it then runs the symdyn_cli target of this tree.
include(${CMAKE_CURRENT_LIST_DIR}/symdynGenerate.cmake)

# Two export sets: the libraries (for the machine they were built for) and
# the tool (symdyn::cli), which a cross build uses from a host install
# together with symdyn_generate(): the version file is arch-independent and
# symdynConfig.cmake loads the libraries only where CMAKE_SIZEOF_VOID_P
# matches (docs/firmware.md).
set(_symdyn_install_targets symdyn)
if(TARGET symdyn_shared)
  list(APPEND _symdyn_install_targets symdyn_shared)
endif()
install(TARGETS ${_symdyn_install_targets} EXPORT symdynTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(TARGET symdyn_cli)
  install(TARGETS symdyn_cli EXPORT symdynToolTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(EXPORT symdynToolTargets NAMESPACE symdyn:: DESTINATION ${SYMDYN_INSTALL_CMAKEDIR})
  set(SYMDYN_HAVE_TOOL 1)
else()
  set(SYMDYN_HAVE_TOOL 0)
endif()
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/symdyn
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(EXPORT symdynTargets NAMESPACE symdyn:: DESTINATION ${SYMDYN_INSTALL_CMAKEDIR})

set(SYMDYN_SIZEOF_VOID_P ${CMAKE_SIZEOF_VOID_P})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/symdynConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/symdynConfig.cmake
  INSTALL_DESTINATION ${SYMDYN_INSTALL_CMAKEDIR})
# Before 1.0 a minor version may change the API (0.2 did, docs/api.md), so a
# request for 0.1 must not be met by 0.2.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(_symdyn_compat SameMinorVersion)
else()
  set(_symdyn_compat SameMajorVersion)
endif()
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/symdynConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY ${_symdyn_compat} ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/symdynConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/symdynConfigVersion.cmake
  ${CMAKE_CURRENT_LIST_DIR}/symdynGenerate.cmake
  DESTINATION ${SYMDYN_INSTALL_CMAKEDIR})

# pkg-config: the prefix is computed from the .pc file's own location, so
# the package stays correct when installed with `cmake --install --prefix`.
set(_symdyn_pcdir "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(SYMDYN_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
  set(SYMDYN_PC_LIBDIR "${CMAKE_INSTALL_FULL_LIBDIR}")
  set(SYMDYN_PC_INCLUDEDIR "${CMAKE_INSTALL_FULL_INCLUDEDIR}")
else()
  file(RELATIVE_PATH _symdyn_up "/root/${_symdyn_pcdir}" "/root")
  string(REGEX REPLACE "/$" "" _symdyn_up "${_symdyn_up}")
  set(SYMDYN_PC_PREFIX "\${pcfiledir}/${_symdyn_up}")
  set(SYMDYN_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
  set(SYMDYN_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
endif()
configure_file(${CMAKE_CURRENT_LIST_DIR}/symdyn.pc.in ${CMAKE_CURRENT_BINARY_DIR}/symdyn.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/symdyn.pc DESTINATION ${_symdyn_pcdir})

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/docs/symdyn.1)
  # The version in its title comes from version.h, as everywhere else.
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/docs/symdyn.1 ${CMAKE_CURRENT_BINARY_DIR}/symdyn.1 @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/symdyn.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()

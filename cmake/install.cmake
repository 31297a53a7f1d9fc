# `cmake --install build --prefix P`: the programs, libsphmap (static and shared), its public
# headers, the I/O module, the shaders, the CMake package (sphmap::sphmap) and sphmap.pc, and the
# Python module (python/CMakeLists.txt). Every path in the installed files is relative to the file
# itself (run paths from $ORIGIN, the package from its own folder, sphmap.pc from ${pcfiledir}),
# so the tree works wherever it is moved: tests/install/install_test.sh moves it and checks.
include(CMakePackageConfigHelpers)
set(SPHMAP_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/sphmap)
set(SPHMAP_INSTALL_SHADERDIR ${CMAKE_INSTALL_DATADIR}/sphmap/shaders)

# Run paths: libsphmap.so finds libsphmap_io.so beside itself, the programs theirs in the library
# folder (io_loader.cpp: the module is dlopen'd by its bare name as the last resort).
file(RELATIVE_PATH SPHMAP_BIN_TO_LIB /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_LIBDIR})
set_target_properties(sphmap_shared PROPERTIES INSTALL_RPATH "$ORIGIN")
set_target_properties(sphmap_cli PROPERTIES INSTALL_RPATH "$ORIGIN/${SPHMAP_BIN_TO_LIB}")
set(SPHMAP_INSTALL_PROGRAMS sphmap_cli)
if(TARGET sphmap-view)
  set_target_properties(sphmap-view PROPERTIES INSTALL_RPATH "$ORIGIN/${SPHMAP_BIN_TO_LIB}")
  list(APPEND SPHMAP_INSTALL_PROGRAMS sphmap-view)
endif()
# A program linking the installed libsphmap.a gets the install's library folder in its run path,
# where the module lies ($<INSTALL_PREFIX> is the prefix the package is found at, not this one).
target_link_options(sphmap INTERFACE $<INSTALL_INTERFACE:LINKER:-rpath,$<INSTALL_PREFIX>/${CMAKE_INSTALL_LIBDIR}>)

set_target_properties(sphmap PROPERTIES EXPORT_NAME sphmap_static)
set_target_properties(sphmap_shared PROPERTIES EXPORT_NAME sphmap_shared)
install(TARGETS ${SPHMAP_INSTALL_PROGRAMS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS sphmap_io LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS sphmap sphmap_shared EXPORT sphmapTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/lib/include/sphmap DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/shaders/ DESTINATION ${SPHMAP_INSTALL_SHADERDIR})
install(EXPORT sphmapTargets NAMESPACE sphmap:: DESTINATION ${SPHMAP_INSTALL_CMAKEDIR})

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/sphmapConfig.cmake.in
  ${CMAKE_BINARY_DIR}/cmake/sphmapConfig.cmake
  INSTALL_DESTINATION ${SPHMAP_INSTALL_CMAKEDIR}
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_LIBDIR SPHMAP_INSTALL_SHADERDIR)
# 0.x: a minor version may change the API.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/sphmapConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/sphmapConfig.cmake ${CMAKE_BINARY_DIR}/cmake/sphmapConfigVersion.cmake
  DESTINATION ${SPHMAP_INSTALL_CMAKEDIR})

# sphmap.pc: prefix found from the file's own folder.
file(RELATIVE_PATH SPHMAP_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" SPHMAP_PC_TO_PREFIX "${SPHMAP_PC_TO_PREFIX}")
configure_file(${CMAKE_CURRENT_LIST_DIR}/sphmap.pc.in ${CMAKE_BINARY_DIR}/cmake/sphmap.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/cmake/sphmap.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The test: install into a folder of the build, move it, build examples/ against it with CMake
# and with pkg-config from separate build folders, run them, import the Python module from it.
if(SPHMAP_BUILD_TESTS AND NOT SPHMAP_SANITIZE)
  add_test(NAME Install.PackageExamplesAndPython
    COMMAND bash ${CMAKE_SOURCE_DIR}/tests/install/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
            "$<IF:$<BOOL:${SPHMAP_BUILD_PYTHON}>,${SPHMAP_PYTHON},>" ${CMAKE_INSTALL_LIBDIR} "${SPHMAP_PYTHON_INSTALL_DIR}")
  set_tests_properties(Install.PackageExamplesAndPython PROPERTIES TIMEOUT 600 LABELS install)
endif()

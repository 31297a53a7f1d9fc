# Each tests/test_*.cpp is one GoogleTest program; CTest discovers its tests (no hand-kept list).
find_package(GTest REQUIRED)
include(GoogleTest)
# The test programs live in build/tests and find the I/O module through their run path
# (build/bin). Under the sanitizers dlopen is ASan's interceptor, which searches its own run path,
# not the program's: there the tests name the module.
set(SPHMAP_TEST_ENVIRONMENT "")
if(SPHMAP_SANITIZE)
  set(SPHMAP_TEST_ENVIRONMENT ENVIRONMENT "SPHMAP_IO_MODULE=${CMAKE_BINARY_DIR}/bin/libsphmap_io.so")
endif()
file(GLOB SPHMAP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${SPHMAP_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sphmap GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json ${OpenCV_LIBS})
  # lib/src: the I/O tests reach the library's internal EXR writer and checker (io/exr_direct.h).
  target_include_directories(${name} PRIVATE ${OpenCV_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/lib/src)
  target_compile_definitions(${name} PRIVATE
    SPHMAP_BIN="$<TARGET_FILE:sphmap_cli>"
    SPHMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    SPHMAP_EXTRA_DATA="${SPHMAP_EXTRA_DATA}"
    SPHMAP_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp")
  add_dependencies(${name} sphmap_cli)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ${SPHMAP_TEST_ENVIRONMENT})
endforeach()
target_link_libraries(test_crop_corpus PRIVATE sphmap_crop_corpus)
target_link_libraries(test_crop_acquisition PRIVATE sphmap_crop_corpus)

# test_chain reads the prefiltered chains back as their users do: through OpenImageIO's
# TextureSystem, and (KTX2) with ktx-parse from npm, a reader sphmap did not write, under Node.
# ktx-parse is pinned in tests/ktx/package-lock.json and installed by `npm ci` into the build
# tree when test_chain is built; no node, npm or registry is a configure or build error.
find_program(SPHMAP_NODE node REQUIRED)
find_program(SPHMAP_NPM npm REQUIRED)
set(SPHMAP_KTX_CHECK_DIR ${CMAKE_BINARY_DIR}/ktx-check)
foreach(f package.json package-lock.json check_ktx2.mjs)
  configure_file(ktx/${f} ${SPHMAP_KTX_CHECK_DIR}/${f} COPYONLY)
endforeach()
add_custom_command(OUTPUT ${SPHMAP_KTX_CHECK_DIR}/npm-ci.stamp
  COMMAND ${SPHMAP_NPM} ci --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${SPHMAP_KTX_CHECK_DIR}/npm-ci.stamp
  WORKING_DIRECTORY ${SPHMAP_KTX_CHECK_DIR}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ktx/package.json ${CMAKE_CURRENT_SOURCE_DIR}/ktx/package-lock.json
  COMMENT "npm ci: ktx-parse for test_chain (into ${SPHMAP_KTX_CHECK_DIR})")
add_custom_target(sphmap_ktx_check DEPENDS ${SPHMAP_KTX_CHECK_DIR}/npm-ci.stamp)
add_dependencies(test_chain sphmap_ktx_check)
target_link_libraries(test_chain PRIVATE OpenImageIO::OpenImageIO)
target_compile_definitions(test_chain PRIVATE SPHMAP_NODE="${SPHMAP_NODE}" SPHMAP_KTX_CHECK_DIR="${SPHMAP_KTX_CHECK_DIR}")

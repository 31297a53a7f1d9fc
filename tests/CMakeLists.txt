# Each tests/test_*.cpp is one GoogleTest program; CTest discovers its tests (no hand-kept list).
find_package(GTest REQUIRED)
include(GoogleTest)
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
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
target_link_libraries(test_crop_corpus PRIVATE sphmap_crop_corpus)
target_link_libraries(test_crop_acquisition PRIVATE sphmap_crop_corpus)

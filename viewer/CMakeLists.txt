# sphmap-view: GLFW + GLM + OpenGL 3.3 core; shaders from shaders/ compiled into the binary.
find_package(glfw3 3.3 REQUIRED)
find_package(OpenGL REQUIRED)
find_package(tinyobjloader QUIET)
find_package(CLI11 REQUIRED)

# ---- shaders/*.glsl|vert|frag → one generated header (rebuilt when a shader changes)
file(GLOB SPHMAP_SHADER_FILES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/shaders/*.glsl ${CMAKE_SOURCE_DIR}/shaders/*.vert ${CMAKE_SOURCE_DIR}/shaders/*.frag)
set(SPHMAP_SHADER_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/sphview/embedded_shaders.h)
add_custom_command(
  OUTPUT ${SPHMAP_SHADER_HEADER}
  COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${CMAKE_SOURCE_DIR}/shaders -DOUTPUT=${SPHMAP_SHADER_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${SPHMAP_SHADER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding shaders/ into sphmap-view"
  VERBATIM)

# ---- the viewer's code as a library, so the tests render in-process with the same code
file(GLOB SPHMAP_VIEW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(sphmap_view_core STATIC ${SPHMAP_VIEW_SOURCES} ${SPHMAP_SHADER_HEADER})
target_include_directories(sphmap_view_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src
                                                   ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(sphmap_view_core PUBLIC GLFW_INCLUDE_NONE)
target_link_libraries(sphmap_view_core PUBLIC sphmap glfw OpenGL::GL glm::glm)
if(TARGET tinyobjloader::tinyobjloader)
  target_link_libraries(sphmap_view_core PRIVATE tinyobjloader::tinyobjloader)
else()
  # Header-only use: tiny_obj_loader.h with TINYOBJLOADER_IMPLEMENTATION in mesh.cpp.
  find_path(TINYOBJLOADER_INCLUDE_DIR tiny_obj_loader.h REQUIRED)
  target_include_directories(sphmap_view_core PRIVATE ${TINYOBJLOADER_INCLUDE_DIR})
  target_compile_definitions(sphmap_view_core PRIVATE SPHMAP_TINYOBJ_HEADER_ONLY)
endif()
target_compile_options(sphmap_view_core PRIVATE -Wall -Wextra)

add_executable(sphmap-view ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(sphmap-view PRIVATE sphmap_view_core CLI11::CLI11)
set_target_properties(sphmap-view PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_compile_options(sphmap-view PRIVATE -Wall -Wextra)

# ---- tests: each viewer/tests/test_viewer*.cpp is a GoogleTest program. They need a GL 3.3
# context, so CTest runs them (and their discovery) through tests/headless_run.sh, which starts
# a private Xvfb (Mesa llvmpipe renders on the CPU; no GPU needed).
if(SPHMAP_BUILD_TESTS)
  # The top level calls enable_testing() after adding this folder; call it here too so that
  # this folder's tests are written into CTest's files.
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  find_program(SPHMAP_XVFB Xvfb)
  if(NOT SPHMAP_XVFB)
    message(WARNING "Xvfb not found: the viewer tests will need a working $DISPLAY")
  endif()
  file(GLOB SPHMAP_VIEW_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_viewer*.cpp)
  foreach(src ${SPHMAP_VIEW_TESTS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE sphmap_view_core GTest::gtest GTest::gtest_main)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    target_compile_definitions(${name} PRIVATE
      SPHMAP_VIEW_BIN="$<TARGET_FILE:sphmap-view>"
      SPHMAP_BIN="$<TARGET_FILE:sphmap_cli>"
      SPHMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      SPHMAP_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp/viewer")
    add_dependencies(${name} sphmap-view)
    set_target_properties(${name} PROPERTIES
      CROSSCOMPILING_EMULATOR "${CMAKE_CURRENT_SOURCE_DIR}/tests/headless_run.sh")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 300 LABELS viewer)
  endforeach()
endif()

# A project of its own, built against an installed sphmap (docs/library.md):
#   cmake -S examples -B build-example -DCMAKE_PREFIX_PATH=/opt/sphmap && cmake --build build-example
# sphere_glossy links libsphmap.so (sphmap::sphmap), sphere_glossy_static libsphmap.a.
cmake_minimum_required(VERSION 3.20)
project(sphmap_examples LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(sphmap 0.1 REQUIRED)
message(STATUS "sphmap ${sphmap_VERSION}: headers ${sphmap_INCLUDE_DIR}, I/O module ${sphmap_IO_MODULE}")

add_executable(sphere_glossy sphere_glossy.cpp)
target_link_libraries(sphere_glossy PRIVATE sphmap::sphmap)

add_executable(sphere_glossy_static sphere_glossy.cpp)
target_link_libraries(sphere_glossy_static PRIVATE sphmap::sphmap_static)

cmake_minimum_required(VERSION 3.20)
project(sphmap VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SPHMAP_BUILD_TESTS "Build the tests" ON)
option(SPHMAP_BUILD_BENCH "Build the benchmark programs" ON)
option(SPHMAP_BUILD_VIEWER "Build sphmap-view (GLFW + OpenGL 3.3)" ON)
option(SPHMAP_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
# The portable code only: no SSE2 reads, no AVX2 kernels (what a CPU other than x86 builds anyway).
option(SPHMAP_NO_SIMD "Compile the SIMD paths out (the portable code gives the same results)" OFF)
# The Python module (python/, pybind11 + NumPy); off by default under the sanitizers, whose runtime
# an uninstrumented interpreter cannot load.
if(SPHMAP_SANITIZE)
  option(SPHMAP_BUILD_PYTHON "Build the Python module sphmap (pybind11, NumPy) and its pytest suite" OFF)
else()
  option(SPHMAP_BUILD_PYTHON "Build the Python module sphmap (pybind11, NumPy) and its pytest suite" ON)
endif()
include(GNUInstallDirs)
# libsphmap_io.so is found by dlopen's own search too (io_loader.cpp): the build tree's programs,
# tests and libraries carry build/bin in their run path; `cmake --install` replaces it with paths
# relative to each installed file (cmake/install.cmake), so no build path reaches the install.
list(APPEND CMAKE_BUILD_RPATH ${CMAKE_BINARY_DIR}/bin)
# The default tests read only what the repository holds (tests/data/: reduced copies, licences in
# tests/data/SOURCES.md). The same tests on the full-size photos and maps run when this names the
# folder that holds them (photos/, openexr/, hdri/); empty, they are reported as skipped.
set(SPHMAP_EXTRA_DATA "" CACHE PATH "Folder of the full-size test data (tests/data/SOURCES.md); empty: those tests are skipped")
if(DEFINED CACHE{SPHMAP_SHARED_DATA})  # the old option, in build folders configured before it went
  message(WARNING "SPHMAP_SHARED_DATA is no longer read: the tests use tests/data; SPHMAP_EXTRA_DATA names the full-size data")
  unset(SPHMAP_SHARED_DATA CACHE)
endif()
if(SPHMAP_EXTRA_DATA AND NOT IS_DIRECTORY "${SPHMAP_EXTRA_DATA}")
  message(FATAL_ERROR "SPHMAP_EXTRA_DATA=${SPHMAP_EXTRA_DATA} is not a folder")
endif()

if(SPHMAP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Debian installs OpenColorIOConfig.cmake directly in /usr/share/cmake, where find_package does not look.
list(APPEND CMAKE_PREFIX_PATH /usr/share/cmake)

find_package(OpenImageIO REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(OpenColorIO REQUIRED)
# Debian's config sits one folder too high, so its computed prefix is "/" and its include path
# "/include" does not exist: point the target at the real headers.
find_path(SPHMAP_OCIO_INCLUDE OpenColorIO/OpenColorIO.h REQUIRED)
set_target_properties(OpenColorIO::OpenColorIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${SPHMAP_OCIO_INCLUDE}")
find_package(OpenCV REQUIRED COMPONENTS core imgproc photo features2d)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # the --json outputs (header only)
find_package(glm REQUIRED)
find_package(Threads REQUIRED)

# ---- libsphmap_io.so: the one file that uses OpenImageIO, a module opened with dlopen on the
# first image read or write (lib/src/io/io_module.h). Linking OIIO into the programs cost every
# run ~0.3 s of CPU in the dynamic loader (docs/design.md, "Architecture"). It links nothing of
# libsphmap: whatever state the I/O needs (the temporary-file registry that SIGINT cleans up,
# OCIO's colour conversion) stays in the program, once.
set(SPHMAP_IO_MODULE_SOURCE ${CMAKE_SOURCE_DIR}/lib/src/io/oiio_module.cpp)
add_library(sphmap_io MODULE ${SPHMAP_IO_MODULE_SOURCE})
set_target_properties(sphmap_io PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin  # beside sphmap and sphmap-view
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(sphmap_io PRIVATE ${CMAKE_SOURCE_DIR}/lib/src)
target_link_libraries(sphmap_io PRIVATE OpenImageIO::OpenImageIO)
target_compile_options(sphmap_io PRIVATE -Wall -Wextra -O3)
if(NOT SPHMAP_SANITIZE)
  # Every symbol resolved at link time: the module must not lean on the program's symbols.
  target_link_options(sphmap_io PRIVATE -Wl,-z,defs)
endif()

# ---- libsphmap: every .cpp under lib/src (adding a layout or kernel touches no list here),
# except the I/O module's
file(GLOB_RECURSE SPHMAP_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/lib/src/*.cpp)
list(REMOVE_ITEM SPHMAP_LIB_SOURCES ${SPHMAP_IO_MODULE_SOURCE})
# Compiled once, position-independent, into both libraries: libsphmap.a (the target `sphmap`,
# which the programs and tests link) and libsphmap.so (`sphmap_shared`); both installed.
add_library(sphmap_objects OBJECT ${SPHMAP_LIB_SOURCES})
set_target_properties(sphmap_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(sphmap_objects PRIVATE ${CMAKE_SOURCE_DIR}/lib/include ${CMAKE_SOURCE_DIR}/lib/src ${OpenCV_INCLUDE_DIRS})
# OpenEXR: EXR read and written directly (lib/src/io/exr_direct.h), with no OIIO module for them.
target_link_libraries(sphmap_objects PRIVATE glm::glm OpenColorIO::OpenColorIO TBB::tbb ${OpenCV_LIBS}
  OpenEXR::OpenEXR OpenEXR::OpenEXRCore)
# -fno-semantic-interposition: -fPIC alone would keep GCC from inlining the library's own
# exported functions into each other (the code the programs run is the same as before).
target_compile_options(sphmap_objects PRIVATE -Wall -Wextra -O3 -fno-semantic-interposition)
target_compile_definitions(sphmap_objects PRIVATE GLM_FORCE_XYZW_ONLY)
if(SPHMAP_NO_SIMD)
  target_compile_definitions(sphmap_objects PRIVATE SPHMAP_NO_SIMD)
endif()
add_library(sphmap STATIC $<TARGET_OBJECTS:sphmap_objects>)
add_library(sphmap_shared SHARED $<TARGET_OBJECTS:sphmap_objects>)
set_target_properties(sphmap_shared PROPERTIES OUTPUT_NAME sphmap VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
if(NOT SPHMAP_SANITIZE)  # (the sanitizers' runtime is the program's, as for sphmap_io)
  target_link_options(sphmap_shared PRIVATE -Wl,-z,defs)
endif()
foreach(lib sphmap sphmap_shared)
  target_include_directories(${lib} PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/lib/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${lib}
    PUBLIC glm::glm Threads::Threads ${CMAKE_DL_LIBS}
    PRIVATE OpenColorIO::OpenColorIO TBB::tbb ${OpenCV_LIBS} OpenEXR::OpenEXR OpenEXR::OpenEXRCore)
  target_compile_definitions(${lib} PUBLIC GLM_FORCE_XYZW_ONLY)
  target_compile_features(${lib} PUBLIC cxx_std_17)
  # Whatever links libsphmap gets the module built too.
  add_dependencies(${lib} sphmap_io)
endforeach()

# ---- the sphmap command: main.cpp + one file per subcommand (self-registering)
file(GLOB SPHMAP_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/*.cpp)
add_executable(sphmap_cli ${SPHMAP_TOOL_SOURCES})
set_target_properties(sphmap_cli PROPERTIES OUTPUT_NAME sphmap RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(sphmap_cli PRIVATE sphmap CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(sphmap_cli PRIVATE -Wall -Wextra)

if(SPHMAP_BUILD_VIEWER AND EXISTS ${CMAKE_SOURCE_DIR}/viewer/CMakeLists.txt)
  add_subdirectory(viewer)
endif()

# The Python module (python/) and `cmake --install` with the CMake package and sphmap.pc (cmake/).
if(SPHMAP_BUILD_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)

# The generated mirror-ball corpus (tests/corpus): used by the tests and by bench_crop_corpus.
if(SPHMAP_BUILD_BENCH OR SPHMAP_BUILD_TESTS)
  add_subdirectory(tests/corpus)
endif()

if(SPHMAP_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(SPHMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  if(SPHMAP_EXTRA_DATA)
    message(STATUS "Full-size data tests: ON, from ${SPHMAP_EXTRA_DATA}")
  else()
    message(STATUS "Full-size data tests: OFF (ctest reports them as skipped); to run them, "
                   "-DSPHMAP_EXTRA_DATA=/path/to/full-size/data (see tests/data/SOURCES.md)")
  endif()
endif()

# libFuzzer targets (clang only), a project of their own so the main build stays compiler-neutral:
#   cmake -S fuzz -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ && cmake --build build-fuzz
# or simply scripts/fuzz, which builds them and runs each for a bounded time.
cmake_minimum_required(VERSION 3.20)
project(sphmap_fuzz LANGUAGES CXX)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
get_filename_component(SPHMAP_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)

list(APPEND CMAKE_PREFIX_PATH /usr/share/cmake)
find_package(OpenImageIO REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(OpenColorIO REQUIRED)
find_path(SPHMAP_OCIO_INCLUDE OpenColorIO/OpenColorIO.h REQUIRED)
set_target_properties(OpenColorIO::OpenColorIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${SPHMAP_OCIO_INCLUDE}")
find_package(OpenCV REQUIRED COMPONENTS core imgproc photo)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(glm REQUIRED)
find_package(Threads REQUIRED)

set(SAN -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
file(GLOB_RECURSE LIB_SOURCES CONFIGURE_DEPENDS ${SPHMAP_ROOT}/lib/src/*.cpp)
# The I/O module's code (lib/src/io/oiio_module.cpp, a dlopen'd module in the main build) is
# linked in here: SPHMAP_IO_STATIC makes io_loader.cpp use it directly, so the fuzzer's coverage
# reaches it and nothing is opened at run time.
add_library(sphmap_fuzzlib STATIC ${LIB_SOURCES})
target_compile_definitions(sphmap_fuzzlib PRIVATE SPHMAP_IO_STATIC)
# fast_kernels_avx2.cpp selects AVX2 + FMA with `#pragma GCC target`, which clang ignores: give
# clang the flags for that file (its code runs only where the CPU has both; the fuzz build is
# for this project's x86-64 machines).
set_source_files_properties(${SPHMAP_ROOT}/lib/src/fast_kernels_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
target_include_directories(sphmap_fuzzlib PUBLIC ${SPHMAP_ROOT}/lib/include PRIVATE ${SPHMAP_ROOT}/lib/src ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(sphmap_fuzzlib PUBLIC GLM_FORCE_XYZW_ONLY)
target_compile_options(sphmap_fuzzlib PUBLIC ${SAN} -fsanitize=fuzzer-no-link)
target_link_options(sphmap_fuzzlib PUBLIC ${SAN})
target_link_libraries(sphmap_fuzzlib PUBLIC glm::glm Threads::Threads
  OpenImageIO::OpenImageIO OpenEXR::OpenEXR OpenEXR::OpenEXRCore OpenColorIO::OpenColorIO TBB::tbb ${OpenCV_LIBS})

# The subcommands (without main.cpp) for the option-parser target.
file(GLOB TOOL_SOURCES CONFIGURE_DEPENDS ${SPHMAP_ROOT}/tools/*.cpp)
list(FILTER TOOL_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")

foreach(name read_image options detect)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE sphmap_fuzzlib)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
target_sources(fuzz_options PRIVATE ${TOOL_SOURCES})
target_include_directories(fuzz_options PRIVATE ${SPHMAP_ROOT}/tools)
target_link_libraries(fuzz_options PRIVATE CLI11::CLI11)

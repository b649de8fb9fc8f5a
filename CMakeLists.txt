cmake_minimum_required(VERSION 3.25)
project(floorbench VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The simulated OpenNI2 device is a plugin that links the simulator: every library is PIC.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# Each library compiles as one translation unit per 8 sources, so the heavy headers (Ceres,
# CLI11, JSON, OpenCV) are parsed once per batch: 9 minutes on 2 cores instead of 13.
# -DCMAKE_UNITY_BUILD=OFF builds file by file.
if(NOT DEFINED CMAKE_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
endif()

option(FLOORBENCH_BUILD_TESTS "Build the GoogleTest suites" ON)
option(FLOORBENCH_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
# Researchers build where they run: the per-pixel loops vectorise to the machine's widest SIMD.
option(FLOORBENCH_NATIVE "Compile for this machine's CPU (-march=native)" ON)

# Hostile input (tools/fuzz.sh, docs/architecture.md): the libFuzzer harnesses in tests/fuzz,
# built with clang, and AddressSanitizer + UndefinedBehaviorSanitizer for any build.
option(FLOORBENCH_SANITIZE "Build with ASan and UBSan" OFF)
option(FLOORBENCH_TSAN "Build with ThreadSanitizer" OFF)
option(FLOORBENCH_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang)" OFF)
option(FLOORBENCH_FUZZ_COVERAGE "With FLOORBENCH_FUZZ: libFuzzer's coverage in all code" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
# lld (tools/install-deps.sh) links five times faster than GNU ld: an ASan test binary in 0.45 s
# instead of 2.3, and a sanitizer tree links some 60 of them.
find_program(FLOORBENCH_LLD ld.lld)
if(FLOORBENCH_LLD)
  add_link_options(-fuse-ld=lld)
endif()
if(FLOORBENCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FLOORBENCH_TSAN)
  if(FLOORBENCH_SANITIZE OR FLOORBENCH_FUZZ)
    message(FATAL_ERROR "FLOORBENCH_TSAN cannot be combined with ASan (FLOORBENCH_SANITIZE, _FUZZ)")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(FLOORBENCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FLOORBENCH_FUZZ needs clang (CXX=clang++); tools/fuzz.sh sets it")
  endif()
  # Coverage guides the fuzzer through the readers; a short smoke run (CI) can do without it.
  if(FLOORBENCH_FUZZ_COVERAGE)
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
endif()
if(FLOORBENCH_NATIVE)
  add_compile_options(-march=native)
  # GCC 12 reports its own AVX-512 intrinsics (inlined from Eigen) as maybe-uninitialized.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()
# Math functions need not set errno, so loops that take square roots vectorise; no result changes.
add_compile_options(-fno-math-errno)
# GCC 12 flags std::string concatenation with a false -Wrestrict at -O3 (GCC bug 105651).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d video videoio highgui)
# What the libraries link; videoio and highgui only in the CLI's plugin (tools/floorbench/opencv_gui.h).
# Not imgcodecs: core reads and writes images with libpng, libjpeg and OpenEXR (core/image_codecs.h);
# imgcodecs brings GDAL, GDCM and a hundred more libraries into every process. Tests use it, as an
# independent reader and writer of their fixtures.
set(FLOORBENCH_OPENCV_LIBS opencv_core opencv_imgproc opencv_calib3d opencv_features2d opencv_video)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(OpenEXR 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(embree 3 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(TBB REQUIRED)
find_package(SQLite3 REQUIRED)
# Real sensors (hw/): neither ships a CMake config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OpenNI2 REQUIRED IMPORTED_TARGET libopenni2)
pkg_check_modules(Freenect REQUIRED IMPORTED_TARGET libfreenect)
# The compressor of the fast PNG writer and of EXR's ZIP chunks (core/png_codec.cc, exr_codec.cc).
pkg_check_modules(Deflate REQUIRED IMPORTED_TARGET libdeflate)
# Debian's fakenect: a libfreenect.so that replays dumps, loaded with LD_LIBRARY_PATH.
pkg_get_variable(FREENECT_LIBDIR libfreenect libdir)
set(FREENECT_FAKENECT_DIR ${FREENECT_LIBDIR}/fakenect)

include(cmake/FloorbenchHelpers.cmake)

if(FLOORBENCH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()
if(FLOORBENCH_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Dependencies point one way: tools -> (sim, hw) -> core.
add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(hw)
add_subdirectory(tools)
if(FLOORBENCH_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(FLOORBENCH_BUILD_BENCHMARKS)
  add_subdirectory(tests/bench)
endif()
# The harnesses: fuzzers with FLOORBENCH_FUZZ, their seeds and regressions replayed by the tests.
if(FLOORBENCH_FUZZ OR FLOORBENCH_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()

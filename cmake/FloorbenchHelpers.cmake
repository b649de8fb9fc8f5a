# Small helpers so every module declares its library, tests and benchmarks the same way.

# floorbench_add_library(NAME SOURCES ... DEPS ...)
function(floorbench_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
endfunction()

# floorbench_hot_code(TARGET [READERS SOURCES...]): the per-pixel loops the tests spend their time
# in (core, sim) are built under ASan without UBSan's alignment, null and object-size checks: with
# them clang inlines none of Eigen's expression templates, and a test rendered frames 180 times
# slower than in Release. ASan still catches null and out-of-bounds accesses there; READERS, the
# sources that parse binary input, keep every check.
function(floorbench_hot_code target)
  cmake_parse_arguments(ARG "" "" "READERS" ${ARGN})
  if(FLOORBENCH_SANITIZE)
    set(checks alignment,null,object-size)
    target_compile_options(${target} PRIVATE $<$<CONFIG:Sanitize>:-fno-sanitize=${checks}>)
    set_source_files_properties(${ARG_READERS} PROPERTIES COMPILE_OPTIONS -fsanitize=${checks})
  endif()
endfunction()

# floorbench_test_flags(TARGET): a test's own code is not fuzzed, so it has no libFuzzer coverage,
# and in the sanitizer trees it is not optimised: a test compiles in half the time (CI builds about
# 60), while the libraries it tests, where the time goes, keep -O1.
function(floorbench_test_flags target)
  if(FLOORBENCH_FUZZ AND FLOORBENCH_FUZZ_COVERAGE)
    target_compile_options(${target} PRIVATE -fno-sanitize=fuzzer-no-link)
  endif()
  if(FLOORBENCH_SANITIZE OR FLOORBENCH_TSAN)
    target_compile_options(${target} PRIVATE $<$<CONFIG:Sanitize>:-O0>)
  endif()
endfunction()

# floorbench_test_pch(TARGET): a test's sources start from tests/testing/pch.h, precompiled once.
function(floorbench_test_pch target)
  floorbench_test_flags(${target})
  # The tests write and read their fixtures with OpenCV's codecs, independent of core's.
  target_link_libraries(${target} PRIVATE opencv_imgcodecs)
  if(TARGET floorbench_test_pch)
    target_precompile_headers(${target} REUSE_FROM floorbench_test_pch)
  endif()
endfunction()

# floorbench_add_test(MODULE NAME SOURCES ... DEPS ...) registers ctest "MODULE/NAME".
function(floorbench_add_test module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  set(target test_${module}_${name})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  floorbench_test_pch(${target})
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME ${module}/${name} COMMAND ${target})
  set_tests_properties(${module}/${name} PROPERTIES TIMEOUT 600)
endfunction()

# floorbench_add_benchmark(NAME SOURCES ... DEPS ...) builds target bench_NAME. With the tests, it
# is also a smoke test, bench/NAME: every benchmark once, one iteration a repetition (no timing is
# checked; a benchmark that aborts fails it).
function(floorbench_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(bench_${name} ${ARG_SOURCES})
  target_link_libraries(bench_${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  if(FLOORBENCH_BUILD_TESTS)
    add_test(NAME bench/${name} COMMAND bench_${name} --benchmark_min_time=0)
    set_tests_properties(bench/${name} PROPERTIES TIMEOUT 120)
  endif()
endfunction()

# floorbench_keep_drivers_loaded(TEST ...): under FLOORBENCH_SANITIZE, these tests (which load
# OpenNI2's drivers) run with tests/sanitizers/keep_drivers_loaded.cc preloaded, so that the
# drivers stay mapped until LeakSanitizer reports and their leaks can be named.
function(floorbench_keep_drivers_loaded)
  if(FLOORBENCH_SANITIZE)
    set_property(TEST ${ARGN} APPEND PROPERTY ENVIRONMENT
      "LD_PRELOAD=$<TARGET_FILE:floorbench_keep_drivers_loaded>"
      "FLOORBENCH_KEEP_LOADED=${CMAKE_BINARY_DIR}/lib/OpenNI2/Drivers")
  endif()
endfunction()

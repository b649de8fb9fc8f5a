# GCC 12 at -O3 flags the tests' std::string concatenations with false bounds warnings (GCC bugs
# 105329, 106199; ASan checks the real thing).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-array-bounds -Wno-stringop-overflow)
endif()

# tests/testing/pch.h, compiled once here and reused by every test (floorbench_add_test): with
# the same flags as the tests, so it is built by an executable that links what they link.
add_executable(floorbench_test_pch testing/pch_main.cc)
target_link_libraries(floorbench_test_pch PRIVATE floorbench_core nlohmann_json::nlohmann_json
  GTest::gtest GTest::gtest_main)
target_precompile_headers(floorbench_test_pch PRIVATE testing/pch.h)
floorbench_test_flags(floorbench_test_pch)
set_target_properties(floorbench_test_pch PROPERTIES UNITY_BUILD OFF
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

if(FLOORBENCH_SANITIZE)
  add_library(floorbench_keep_drivers_loaded SHARED sanitizers/keep_drivers_loaded.cc)
  target_link_libraries(floorbench_keep_drivers_loaded PRIVATE ${CMAKE_DL_LIBS})
  # Uninstrumented: it is preloaded into the shell and unshare that start a test too.
  target_compile_options(floorbench_keep_drivers_loaded PRIVATE -fno-sanitize=all)
  target_link_options(floorbench_keep_drivers_loaded PRIVATE -fno-sanitize=all)
endif()
add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(hw)
add_subdirectory(tools)

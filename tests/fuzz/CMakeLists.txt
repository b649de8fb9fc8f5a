# The harnesses as one library (harnesses.h), shared by the fuzzers and the test suite.
add_library(floorbench_fuzz_harnesses STATIC fuzz_input.cc harnesses.cc seeds.cc)
target_link_libraries(floorbench_fuzz_harnesses PUBLIC floorbench_cli)
# The harnesses are named after the readers' types (Trajectory, Rig): not one translation unit.
set_target_properties(floorbench_fuzz_harnesses PROPERTIES UNITY_BUILD OFF)
target_compile_definitions(floorbench_fuzz_harnesses PUBLIC
  FLOORBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Every seed is read and every kept crash (regressions/HARNESS/) read or refused in one line.
if(FLOORBENCH_BUILD_TESTS)
  floorbench_add_test(fuzz harnesses SOURCES harnesses_test.cc DEPS floorbench_fuzz_harnesses)
endif()

# The fuzzers: one libFuzzer binary, fuzz_floorbench, and a link fuzz_NAME to it per harness (the
# name picks the harness; one link step instead of one per harness). Names from harnesses.cc.
if(FLOORBENCH_FUZZ)
  add_executable(fuzz_floorbench harness_main.cc)
  target_link_libraries(fuzz_floorbench PRIVATE floorbench_fuzz_harnesses)
  target_link_options(fuzz_floorbench PRIVATE -fsanitize=fuzzer)
  file(STRINGS harnesses.cc entries REGEX "^ *\\{\"[a-z0-9_]+\", ")
  foreach(entry IN LISTS entries)
    string(REGEX REPLACE "^ *\\{\"([a-z0-9_]+)\".*" "\\1" name "${entry}")
    add_custom_command(TARGET fuzz_floorbench POST_BUILD
      COMMAND ${CMAKE_COMMAND} -E create_symlink fuzz_floorbench fuzz_${name}
      WORKING_DIRECTORY ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
  endforeach()
  add_custom_target(fuzzers DEPENDS fuzz_floorbench)
endif()

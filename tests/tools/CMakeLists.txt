floorbench_add_test(tools cli SOURCES cli_test.cc DEPS floorbench_core nlohmann_json::nlohmann_json)
target_compile_definitions(test_tools_cli PRIVATE FLOORBENCH_BIN="$<TARGET_FILE:floorbench>")
add_dependencies(test_tools_cli floorbench)
floorbench_add_test(tools scenegen_cli SOURCES scenegen_cli_test.cc
  DEPS floorbench_scenegen floorbench_sim nlohmann_json::nlohmann_json)
target_compile_definitions(test_tools_scenegen_cli PRIVATE FLOORBENCH_BIN="$<TARGET_FILE:floorbench>")
add_dependencies(test_tools_scenegen_cli floorbench)
floorbench_add_test(tools dataset_cli SOURCES dataset_cli_test.cc DEPS floorbench_sim)
target_compile_definitions(test_tools_dataset_cli PRIVATE FLOORBENCH_BIN="$<TARGET_FILE:floorbench>"
  FLOORBENCH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
add_dependencies(test_tools_dataset_cli floorbench)
floorbench_add_test(tools eval_cli SOURCES eval_cli_test.cc DEPS floorbench_core)
target_compile_definitions(test_tools_eval_cli PRIVATE FLOORBENCH_BIN="$<TARGET_FILE:floorbench>")
add_dependencies(test_tools_eval_cli floorbench)
floorbench_add_test(tools sweep_cli SOURCES sweep_cli_test.cc DEPS floorbench_core SQLite::SQLite3)
target_compile_definitions(test_tools_sweep_cli PRIVATE FLOORBENCH_BIN="$<TARGET_FILE:floorbench>"
  FLOORBENCH_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")
add_dependencies(test_tools_sweep_cli floorbench)
# sweep --slurm on a one-node Slurm cluster the test starts and stops (root, slurm-wlm, munge).
floorbench_add_test(tools sweep_slurm SOURCES sweep_slurm_test.cc
  DEPS floorbench_core SQLite::SQLite3)
target_compile_definitions(test_tools_sweep_slurm PRIVATE FLOORBENCH_BIN="$<TARGET_FILE:floorbench>")
add_dependencies(test_tools_sweep_slurm floorbench)
set_tests_properties(tools/sweep_slurm PROPERTIES TIMEOUT 420
  SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
# The same commands called in process through the floorbench_cli library.
floorbench_add_test(tools cli_inprocess SOURCES cli_inprocess_test.cc
  DEPS floorbench_cli floorbench_core nlohmann_json::nlohmann_json)
# The detector registry and the options schema.
floorbench_add_test(tools detectors SOURCES detectors_test.cc DEPS floorbench_detectors)
# Every registered detector, and one registered only in the test, through segment, eval, sweep.
floorbench_add_test(tools registry_cli SOURCES registry_cli_test.cc
  DEPS floorbench_cli SQLite::SQLite3)
target_compile_definitions(test_tools_registry_cli PRIVATE
  FLOORBENCH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
floorbench_add_test(tools set_cli SOURCES set_cli_test.cc DEPS floorbench_core SQLite::SQLite3)
target_compile_definitions(test_tools_set_cli PRIVATE FLOORBENCH_BIN="$<TARGET_FILE:floorbench>"
  FLOORBENCH_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")
add_dependencies(test_tools_set_cli floorbench)
# The monocular detector's commands: calibrate-r1, homography (pair, video, dataset), experiment.
floorbench_add_test(tools homography_cli SOURCES homography_cli_test.cc
  DEPS floorbench_cli floorbench_core nlohmann_json::nlohmann_json opencv_videoio)
target_compile_definitions(test_tools_homography_cli PRIVATE FLOORBENCH_BIN="$<TARGET_FILE:floorbench>"
  FLOORBENCH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
add_dependencies(test_tools_homography_cli floorbench)
floorbench_add_test(tools calibrate_r1_cli SOURCES calibrate_r1_cli_test.cc
  DEPS floorbench_core floorbench_sim nlohmann_json::nlohmann_json)
target_compile_definitions(test_tools_calibrate_r1_cli PRIVATE
  FLOORBENCH_BIN="$<TARGET_FILE:floorbench>" FLOORBENCH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
add_dependencies(test_tools_calibrate_r1_cli floorbench)
# live, play and export fakenect: the simulator, fakenect and no device at all.
floorbench_add_test(tools live_cli SOURCES live_cli_test.cc
  DEPS floorbench_hw floorbench_core nlohmann_json::nlohmann_json)
target_compile_definitions(test_tools_live_cli PRIVATE FLOORBENCH_BIN="$<TARGET_FILE:floorbench>"
  FLOORBENCH_FAKENECT_DIR="${FREENECT_FAKENECT_DIR}")
add_dependencies(test_tools_live_cli floorbench)
# live and play through OpenNI2 and the simulated device, in a private mount namespace.
add_executable(test_tools_live_openni2_cli live_openni2_cli_test.cc)
floorbench_test_pch(test_tools_live_openni2_cli)
target_link_libraries(test_tools_live_openni2_cli PRIVATE floorbench_hw floorbench_core
  nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
set_target_properties(test_tools_live_openni2_cli PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_compile_definitions(test_tools_live_openni2_cli PRIVATE
  FLOORBENCH_BIN="$<TARGET_FILE:floorbench>")
add_dependencies(test_tools_live_openni2_cli floorbench floorbench_openni2_driver)
add_test(NAME tools/live_openni2_cli COMMAND ${PROJECT_SOURCE_DIR}/tests/hw/with_sim_openni2.sh
  ${CMAKE_BINARY_DIR}/lib/OpenNI2/OpenNI.ini $<TARGET_FILE:test_tools_live_openni2_cli>)
set_tests_properties(tools/live_openni2_cli PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
floorbench_keep_drivers_loaded(tools/live_cli tools/live_openni2_cli)
# Under TSan (tools/sanitize.sh tsan): the cases that run the parallel evaluation and sweep loops
# with their progress bar, not the ones that only refuse bad input or run the same loops dozens
# of times over (a whole experiment); with them, these two took 290 s at TSan's speed.
if(FLOORBENCH_TSAN)
  set_property(TEST tools/eval_cli APPEND PROPERTY ENVIRONMENT
    "GTEST_FILTER=-*OnePassEqualsRunningEveryThreshold:*BadInputs:*Experiment*")
  set_property(TEST tools/sweep_cli APPEND PROPERTY ENVIRONMENT
    "GTEST_FILTER=-*Refuses*:*SlurmSubmission*")
endif()

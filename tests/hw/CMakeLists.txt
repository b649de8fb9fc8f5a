# hw/: sources, recorder and simulated devices, through the real OpenNI2 and libfreenect.
floorbench_add_test(hw folder_source SOURCES folder_source_test.cc DEPS floorbench_hw floorbench_sim)
floorbench_add_test(hw recorder SOURCES recorder_test.cc DEPS floorbench_hw)
floorbench_add_test(hw fakenect_dump SOURCES fakenect_dump_test.cc DEPS floorbench_hw)
# Through OpenNI2 with the simulated device: the test runs in a private mount namespace whose
# /etc/openni2/OpenNI.ini names build/lib/OpenNI2/Drivers (with_sim_openni2.sh; needs root).
add_executable(test_hw_openni2 openni2_test.cc)
target_link_libraries(test_hw_openni2 PRIVATE floorbench_hw floorbench_sim GTest::gtest
  GTest::gtest_main)
set_target_properties(test_hw_openni2 PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(test_hw_openni2 floorbench_openni2_driver)
floorbench_test_pch(test_hw_openni2)
target_compile_definitions(test_hw_openni2 PRIVATE FLOORBENCH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
add_test(NAME hw/openni2 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/with_sim_openni2.sh
  ${CMAKE_BINARY_DIR}/lib/OpenNI2/OpenNI.ini $<TARGET_FILE:test_hw_openni2>)
set_tests_properties(hw/openni2 PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
# With the system's own configuration: no device at all.
floorbench_add_test(hw openni2_no_device SOURCES openni2_no_device_test.cc DEPS floorbench_hw)
# Through Debian's fakenect, loaded in place of libfreenect.
floorbench_add_test(hw freenect SOURCES freenect_test.cc
  DEPS floorbench_hw floorbench_devices floorbench_sim)
set_tests_properties(hw/freenect PROPERTIES ENVIRONMENT "LD_LIBRARY_PATH=${FREENECT_FAKENECT_DIR}")
# The real libfreenect with no Kinect plugged in.
floorbench_add_test(hw freenect_no_device SOURCES freenect_no_device_test.cc DEPS floorbench_hw)
target_compile_definitions(test_hw_folder_source PRIVATE FLOORBENCH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
floorbench_keep_drivers_loaded(hw/openni2 hw/openni2_no_device)
# Under TSan: every case drives the device's frame thread; the one left out renders a recipe
# frame by frame in that thread, which takes most of a minute at TSan's speed.
# Alone: a live frame waits two frame periods for its colour frame, and GCC's TSan beside the CLI
# tests made the device miss that (the colour served was the frame before, the designed fallback).
if(FLOORBENCH_TSAN)
  set_property(TEST hw/openni2 APPEND PROPERTY ENVIRONMENT
    "GTEST_FILTER=-*LiveRecipeEqualsTheDataset")
  set_tests_properties(hw/openni2 PROPERTIES RUN_SERIAL TRUE)
endif()

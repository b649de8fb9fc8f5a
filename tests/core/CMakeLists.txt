foreach(name analytic_scene curve depth_io detectors evaluation metrics overlay plane sequence
    ground_homography ground_mask homography_search mono_evaluation mono_features r1_calibration
    kinect_raw ground_spread band_sweep image_io)
  floorbench_add_test(core ${name} SOURCES ${name}_test.cc DEPS floorbench_core)
endforeach()
# Every depth detector on a real Kinect frame kept in the repository (tests/data/cape_tunnel).
floorbench_add_test(core real_frame SOURCES real_frame_test.cc DEPS floorbench_core)
target_compile_definitions(test_core_real_frame PRIVATE
  FLOORBENCH_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")

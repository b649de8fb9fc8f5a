floorbench_add_library(floorbench_core
  SOURCES
    analytic_scene.cc camera.cc curve.cc curve_detectors.cc depth_io.cc image_io.cc storage_file.cc evaluation.cc metrics.cc
    ground_spread.cc overlay.cc plane_detector.cc roll_compensated.cc segmentation.cc sequence.cc threshold.cc
    types.cc vdisparity.cc png_codec.cc jpeg_codec.cc exr_codec.cc
    ground_homography.cc ground_mask.cc homography_search.cc mono_detector.cc mono_evaluation.cc
    mono_features.cc r1_calibration.cc kinect_raw.cc
  DEPS Eigen3::Eigen Ceres::ceres ${FLOORBENCH_OPENCV_LIBS} PNG::PNG PkgConfig::Deflate JPEG::JPEG OpenEXR::OpenEXR
  OpenEXR::OpenEXRCore)
floorbench_hot_code(floorbench_core READERS depth_io.cc image_io.cc kinect_raw.cc storage_file.cc
  png_codec.cc jpeg_codec.cc exr_codec.cc)
target_include_directories(floorbench_core PUBLIC ${OpenCV_INCLUDE_DIRS})

floorbench_add_library(floorbench_sim
  SOURCES raycaster.cc scene.cc sensor_model.cc
  DEPS floorbench_core embree TinyGLTF::TinyGLTF TBB::tbb)

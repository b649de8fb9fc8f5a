floorbench_add_library(floorbench_sim
  SOURCES dataset.cc raycaster.cc scene.cc sensor_model.cc trajectory.cc
  DEPS floorbench_core embree TinyGLTF::TinyGLTF TBB::tbb nlohmann_json::nlohmann_json)

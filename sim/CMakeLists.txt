floorbench_add_library(floorbench_sim
  SOURCES
    dataset.cc floor_relief.cc gltf_loader.cc raycaster.cc recipe.cc rgb_camera.cc scene.cc
    sensor_model.cc shading.cc trajectory.cc live_renderer.cc noise.cc
  DEPS floorbench_core embree TinyGLTF::TinyGLTF TBB::tbb nlohmann_json::nlohmann_json)
floorbench_hot_code(floorbench_sim READERS gltf_loader.cc)
# The procedural scene generator beside the simulator: sim reads the .glb files it writes.
add_subdirectory(scenegen)
# Simulated devices: the OpenNI2 driver plugin and fakenect dumps.
add_subdirectory(devices)

set(FLOORBENCH_SIM_SOURCES
  dataset.cc raycaster.cc recipe.cc rgb_camera.cc scene.cc sensor_model.cc shading.cc trajectory.cc)
# The procedural scene generator (floorbench scenegen).
set(FLOORBENCH_SCENEGEN_SOURCES
  scenegen_blocks.cc scenegen_gltf.cc scenegen_presets.cc scenegen_spec.cc scenegen_textures.cc)
floorbench_add_library(floorbench_sim
  SOURCES ${FLOORBENCH_SIM_SOURCES} ${FLOORBENCH_SCENEGEN_SOURCES}
  DEPS floorbench_core embree TinyGLTF::TinyGLTF TBB::tbb nlohmann_json::nlohmann_json)
# Generated scenes are committed and compared byte for byte: no fused multiply-adds, so the bytes
# do not depend on whether the build machine has FMA.
set_source_files_properties(${FLOORBENCH_SCENEGEN_SOURCES} PROPERTIES COMPILE_OPTIONS
  "-ffp-contract=off")

foreach(name dataset floor_relief gltf_loader live_renderer mono_truth r1_render raycaster
    recipe_realism rgb self_calibrated_band sensor_model shading trajectory virtual_plane noise)
  floorbench_add_test(sim ${name} SOURCES ${name}_test.cc DEPS floorbench_sim)
endforeach()
foreach(name live_renderer r1_render recipe_realism self_calibrated_band virtual_plane)
  target_compile_definitions(test_sim_${name} PRIVATE
    FLOORBENCH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
endforeach()
# Scene generator tests; they load what it writes with the simulator's glTF loader.
floorbench_add_test(sim scenegen SOURCES scenegen_test.cc DEPS floorbench_scenegen floorbench_sim)
floorbench_add_test(sim bundled_scenes SOURCES bundled_scenes_test.cc
  DEPS floorbench_scenegen floorbench_sim)
target_compile_definitions(test_sim_bundled_scenes PRIVATE
  FLOORBENCH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")

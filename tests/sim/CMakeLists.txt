foreach(name raycaster rgb scene sensor_model shading trajectory)
  floorbench_add_test(sim ${name} SOURCES ${name}_test.cc DEPS floorbench_sim)
endforeach()
# Scene generator tests.
floorbench_add_test(sim scenegen SOURCES scenegen_test.cc DEPS floorbench_sim)
floorbench_add_test(sim bundled_scenes SOURCES bundled_scenes_test.cc DEPS floorbench_sim)
target_compile_definitions(test_sim_bundled_scenes PRIVATE
  FLOORBENCH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")

foreach(name raycaster rgb scene sensor_model shading trajectory)
  floorbench_add_test(sim ${name} SOURCES ${name}_test.cc DEPS floorbench_sim)
endforeach()
# Scene generator tests.
floorbench_add_test(sim scenegen SOURCES scenegen_test.cc DEPS floorbench_sim)

foreach(name raycaster scene sensor_model trajectory)
  floorbench_add_test(sim ${name} SOURCES ${name}_test.cc DEPS floorbench_sim)
endforeach()

foreach(name analytic_scene curve depth_io detectors evaluation metrics overlay plane sequence)
  floorbench_add_test(core ${name} SOURCES ${name}_test.cc DEPS floorbench_core)
endforeach()

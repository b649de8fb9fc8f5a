add_executable(floorbench main.cc cmd_demo.cc cmd_noise.cc cmd_render.cc cmd_scenegen.cc cmd_segment.cc
  methods.cc)
target_include_directories(floorbench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(floorbench PRIVATE floorbench_core floorbench_sim CLI11::CLI11 nlohmann_json::nlohmann_json)

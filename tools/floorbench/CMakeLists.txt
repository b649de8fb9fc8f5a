add_executable(floorbench main.cc
  cmd_dataset.cc cmd_demo.cc cmd_eval.cc cmd_experiment.cc cmd_noise.cc cmd_preview.cc
  cmd_render.cc cmd_scenegen.cc cmd_segment.cc cmd_sweep.cc frames.cc methods.cc sweep_db.cc)
target_include_directories(floorbench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(floorbench PRIVATE floorbench_core floorbench_sim CLI11::CLI11
  nlohmann_json::nlohmann_json SQLite::SQLite3)
# Where bundled scene names and recipes resolve unless --scenes or $FLOORBENCH_SCENES says.
target_compile_definitions(floorbench PRIVATE FLOORBENCH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
  FLOORBENCH_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")

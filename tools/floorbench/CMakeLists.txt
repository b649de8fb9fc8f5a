add_subdirectory(detectors)
# The subcommands as a library (floorbench::cli::Main in cli.h), so tests can run them in process.
add_library(floorbench_cli STATIC cli.cc cli_options.cc
  cmd_dataset.cc cmd_demo.cc cmd_eval.cc cmd_experiment.cc cmd_noise.cc cmd_preview.cc
  cmd_methods.cc cmd_render.cc cmd_scenegen.cc cmd_segment.cc cmd_sweep.cc detector_flags.cc
  evaluate_dataset.cc evaluation_files.cc frames.cc recipes.cc sweep_db.cc sweep_spec.cc
  sweep_cells.cc sweep_shards.cc sweep_cluster.cc slurm.cc
  cmd_calibrate_r1.cc cmd_homography.cc evaluate_pairs.cc experiment_homography.cc mono_overlay.cc
  cmd_live.cc cmd_export.cc live_loop.cc sim_source.cc opencv_gui.cc)
target_include_directories(floorbench_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(floorbench_cli PUBLIC floorbench_core floorbench_detectors floorbench_sim floorbench_hw floorbench_devices floorbench_scenegen CLI11::CLI11
  nlohmann_json::nlohmann_json SQLite::SQLite3 ${CMAKE_DL_LIBS})
# Where bundled scene names and recipes resolve unless --scenes or $FLOORBENCH_SCENES says.
target_compile_definitions(floorbench_cli PRIVATE
  FLOORBENCH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
  FLOORBENCH_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools"
  FLOORBENCH_PLUGIN_DIR="${CMAKE_BINARY_DIR}/lib/floorbench")
# videoio and highgui (FFmpeg, GStreamer, Qt) only in a plugin, loaded on demand (opencv_gui.h).
add_library(floorbench_opencv_gui MODULE opencv_gui_plugin.cc)
target_include_directories(floorbench_opencv_gui PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(floorbench_opencv_gui PRIVATE opencv_core opencv_videoio opencv_highgui)
set_target_properties(floorbench_opencv_gui PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/floorbench)
add_dependencies(floorbench_cli floorbench_opencv_gui)

add_executable(floorbench main.cc)
target_link_libraries(floorbench PRIVATE floorbench_cli)

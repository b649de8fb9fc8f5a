// floorbench: ground-plane detection test bench. One binary, one subcommand per job.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>

#include "core/types.h"
#include "tools/floorbench/commands.h"

namespace {

// The rig options render and preview share.
void AddRigOptions(CLI::App* cmd, std::string* rig, std::optional<double>* height,
                   std::optional<double>* pitch, std::optional<double>* roll) {
  cmd->add_option("--rig", *rig, "Rig JSON: height_m, pitch_deg, roll_deg, rgb_camera, ...");
  cmd->add_option("--height", *height, "Camera height above the floor (m)");
  cmd->add_option("--pitch", *pitch, "Camera pitch, down positive (deg)");
  cmd->add_option("--roll", *roll, "Camera roll, right side down positive (deg)");
}

// How much of a recipe to render and where its scenes are: dataset make and experiment share it.
void AddRecipeOptions(CLI::App* cmd, int* frames, double* scale, std::string* scenes) {
  cmd->add_option("--frames", *frames, "At most this many frames per shot (0 = all)")
      ->capture_default_str();
  cmd->add_option("--scale", *scale, "Image size factor (0.25 = 160x120)")->capture_default_str();
  cmd->add_option("--scenes", *scenes,
                  "Scenes folder (default: $FLOORBENCH_SCENES, else the source tree's scenes/)");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace floorbench::cli;
  CLI::App app{"floorbench: a simulation-backed test bench for ground-plane detection"};
  app.require_subcommand(1);

  DemoArgs demo;
  CLI::App* demo_cmd = app.add_subcommand(
      "demo", "Synthesise analytic depth frames, run every method, print accuracy and speed");
  demo_cmd->add_option("--out", demo.out, "Folder for overlays and summary.json")
      ->capture_default_str();
  demo_cmd->add_option("--repeats", demo.repeats, "Timed runs per method")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  demo_cmd->add_option("--seed", demo.seed, "Noise seed")->capture_default_str();

  CalibrateArgs calibrate;
  CLI::App* calibrate_cmd = app.add_subcommand(
      "calibrate", "Fit A1's reference ground curve to a ground-only depth frame");
  calibrate_cmd->add_option("--depth", calibrate.depth, "Ground-only depth frame (PNG or EXR)")
      ->required();
  calibrate_cmd->add_option("--out", calibrate.out, "Reference curve to write (.json)")->required();
  calibrate_cmd->add_option("--intrinsics", calibrate.intrinsics,
                            "Camera intrinsics (OpenCV YAML/JSON); default Kinect v1");
  calibrate_cmd
      ->add_option("--depth-scale", calibrate.depth_scale,
                   "PNG counts per metre (1000 = mm, 5000 = TUM)")
      ->capture_default_str();
  calibrate_cmd
      ->add_option("--loss", calibrate.loss_scale_m,
                   "Cauchy loss scale in metres; 0 = plain least squares")
      ->capture_default_str();

  RenderArgs render;
  CLI::App* render_cmd = app.add_subcommand(
      "render", "Render Kinect-like depth and exact ground truth from a glTF scene");
  render_cmd->add_option("--scene", render.scene, "glTF 2.0 scene (.gltf or .glb)")->required();
  AddRigOptions(render_cmd, &render.rig, &render.height, &render.pitch, &render.roll);
  render_cmd->add_option("--trajectory", render.trajectory, "Trajectory JSON (docs/formats.md)");
  render_cmd->add_option("--frames", render.frames, "Frames to render (0 = the trajectory's)")
      ->capture_default_str();
  render_cmd->add_option("--sensor", render.sensor, "kinect | kinect_near | none | FILE.json")
      ->capture_default_str();
  render_cmd->add_option("--intrinsics", render.intrinsics, "Depth camera intrinsics file");
  render_cmd->add_option("--seed", render.seed, "Noise seed")->capture_default_str();
  render_cmd->add_flag("--no-rgb", render.no_rgb, "Skip the RGB camera (depth and labels only)");
  render_cmd->add_option("--out", render.out, "New dataset folder")->required();

  EvalArgs eval;
  CLI::App* eval_cmd = app.add_subcommand(
      "eval", "Score a detector on a dataset over a threshold grid: ROC, AUC, per-frame metrics");
  eval_cmd->add_option("--dataset", eval.dataset, "Dataset folder (render, dataset make, TUM)")
      ->required();
  eval_cmd->add_option("--method", eval.method, "a1 | a2 | a3 | vdisp | plane")
      ->required()
      ->check(CLI::IsMember({"a1", "a2", "a3", "vdisp", "plane"}));
  eval_cmd->add_option("--reference", eval.reference,
                       "A1 reference curve (default: fitted on DATASET/ground_only)");
  eval_cmd->add_option("--thresholds", eval.thresholds,
                       "Band half-widths: LIST (0.02,0.05) or START:STOP:STEP; default per method");
  eval_cmd->add_option("--intrinsics", eval.intrinsics,
                       "Depth intrinsics (default: the dataset's sequence.json, else Kinect v1)");
  eval_cmd->add_option("--depth-scale", eval.depth_scale,
                       "PNG counts per metre (default 1000; 5000 for TUM folders)");
  eval_cmd->add_option("--out", eval.out, "New report folder")->required();

  ExperimentArgs experiment;
  CLI::App* experiment_cmd = app.add_subcommand(
      "experiment", "Reproduce a paper's experiments on the recipe datasets, with a report");
  experiment_cmd->add_option("name", experiment.name, "paper (the depth paper's section 3)")
      ->required()
      ->check(CLI::IsMember({"paper"}));
  experiment_cmd->add_option("--out", experiment.out, "Report folder")->capture_default_str();
  experiment_cmd->add_option("--data", experiment.data,
                             "Where the datasets are rendered or reused (default OUT/data)");
  AddRecipeOptions(experiment_cmd, &experiment.frames, &experiment.scale, &experiment.scenes);

  SweepArgs sweep;
  CLI::App* sweep_cmd = app.add_subcommand(
      "sweep", "Sensitivity sweep: render, segment and score a grid of cells into SQLite");
  sweep_cmd->add_option("spec", sweep.spec, "Sweep spec JSON (docs/experiments.md)")->required();
  sweep_cmd->add_option("--db", sweep.db, "SQLite database (default: the spec's name .sqlite)");
  sweep_cmd->add_option("--max-cells", sweep.max_cells,
                        "Stop after this many rendering cells (a later run resumes)");
  sweep_cmd->add_option("--scenes", sweep.scenes, "Scenes folder (see dataset)");

  DatasetArgs dataset;
  CLI::App* dataset_cmd =
      app.add_subcommand("dataset", "Render the bundled dataset recipes (scenes/recipes)");
  dataset_cmd->require_subcommand(1);
  CLI::App* dataset_list = dataset_cmd->add_subcommand("list", "List the recipes");
  CLI::App* dataset_make = dataset_cmd->add_subcommand("make", "Render a recipe into a folder");
  dataset_list->add_option("--scenes", dataset.scenes,
                           "Scenes folder (default: $FLOORBENCH_SCENES, else scenes/)");
  dataset_make->add_option("name", dataset.name, "Recipe name (dataset list) or recipe .json")
      ->required();
  dataset_make->add_option("--out", dataset.out, "New dataset folder (default: the recipe's name)");
  AddRecipeOptions(dataset_make, &dataset.frames, &dataset.scale, &dataset.scenes);
  dataset_make->add_flag("--no-rgb", dataset.no_rgb, "Skip the RGB camera");

  PreviewArgs preview;
  CLI::App* preview_cmd = app.add_subcommand(
      "preview", "Render one frame of a scene as a picture: RGB, sensor depth, exact labels");
  preview_cmd->add_option("--scene", preview.scene, "glTF 2.0 scene (.gltf or .glb)")->required();
  AddRigOptions(preview_cmd, &preview.rig, &preview.height, &preview.pitch, &preview.roll);
  preview_cmd->add_option("--x", preview.x, "Robot x on the floor (m)")->capture_default_str();
  preview_cmd->add_option("--z", preview.z, "Robot z on the floor (m)")->capture_default_str();
  preview_cmd->add_option("--yaw", preview.yaw, "Robot heading (deg; 0 faces +z)")
      ->capture_default_str();
  preview_cmd->add_option("--sensor", preview.sensor, "kinect | kinect_near | none | FILE.json")
      ->capture_default_str();
  preview_cmd->add_option("--out", preview.out, "Picture to write (.png)")->required();

  NoiseArgs noise;
  CLI::App* noise_cmd = app.add_subcommand(
      "noise-profile", "Simulated depth noise of a sensor model against Nguyen et al.'s model");
  noise_cmd->add_option("--sensor", noise.sensor, "kinect | kinect_near | none | FILE.json")
      ->capture_default_str();
  noise_cmd->add_option("--out", noise.out, "CSV to write (z, simulated and Nguyen sigma)");
  noise_cmd->add_option("--seed", noise.seed, "Noise seed")->capture_default_str();

  ScenegenArgs scenegen;
  CLI::App* scenegen_cmd = app.add_subcommand(
      "scenegen", "Generate a labelled indoor glTF scene (.glb) from a preset or a JSON spec");
  scenegen_cmd->add_flag("--list", scenegen.list, "List the presets and exit");
  scenegen_cmd->add_option("--preset", scenegen.preset, "Preset name (see --list)");
  scenegen_cmd->add_option("--spec", scenegen.spec, "Scene spec JSON (docs/scenegen.md)");
  scenegen_cmd->add_option("--seed", scenegen.seed, "Seed of textures and scattered objects")
      ->capture_default_str();
  scenegen_cmd->add_option("--out", scenegen.out, "Scene to write (.glb)");
  scenegen_cmd->add_option("--write-spec", scenegen.write_spec,
                           "Also write the full spec (every default filled in) as JSON");

  SegmentArgs segment;
  CLI::App* segment_cmd = app.add_subcommand("segment",
                                             "Label a depth frame (or a folder of them) as ground, "
                                             "obstacle and drop-off");
  segment_cmd->add_option("--method", segment.method, "a1 | a2 | a3 | vdisp | plane")
      ->required()
      ->check(CLI::IsMember({"a1", "a2", "a3", "vdisp", "plane"}));
  segment_cmd->add_option("--depth", segment.depth, "Depth frame (PNG/EXR) or folder of frames")
      ->required();
  segment_cmd
      ->add_option("--labels", segment.labels,
                   "Label PNG to write (a folder when --depth is a folder)")
      ->required();
  segment_cmd->add_option("--overlay", segment.overlay,
                          "Colour overlay PNG to write (a folder when --depth is a folder)");
  segment_cmd->add_option("--reference", segment.reference, "A1 reference curve (calibrate)");
  segment_cmd->add_option("--threshold", segment.threshold,
                          "Band half-width: m of depth (a1-a3), m of height (plane), px of "
                          "disparity (vdisp)");
  segment_cmd
      ->add_option("--threshold-mode", segment.threshold_mode,
                   "constant | sensor (default: sensor for plane, constant otherwise)")
      ->check(CLI::IsMember({"constant", "sensor"}));
  segment_cmd->add_option("--intrinsics", segment.intrinsics,
                          "Camera intrinsics (OpenCV YAML/JSON); default Kinect v1");
  segment_cmd->add_option(
      "--depth-scale", segment.depth_scale,
      "PNG counts per metre (default 1000 = mm; 5000 for a TUM folder with depth.txt)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (*demo_cmd) return RunDemo(demo);
    if (*calibrate_cmd) return RunCalibrate(calibrate);
    if (*render_cmd) return RunRender(render);
    if (*noise_cmd) return RunNoiseProfile(noise);
    if (*segment_cmd) return RunSegment(segment);
    if (*scenegen_cmd) return RunScenegen(scenegen);
    if (*eval_cmd) return RunEval(eval);
    if (*experiment_cmd) return RunExperiment(experiment);
    if (*sweep_cmd) return RunSweep(sweep);
    if (*dataset_list) return RunDatasetList(dataset);
    if (*dataset_make) return RunDatasetMake(dataset);
    if (*preview_cmd) return RunPreview(preview);
  } catch (const floorbench::InputError& e) {
    std::fprintf(stderr, "floorbench: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "floorbench: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}

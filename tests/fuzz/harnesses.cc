// Each harness calls the reader the CLI calls, then what the CLI does with the result before any
// output is written (a scene spec is built, a sweep spec's inputs checked, a folder's frames read).
#include "tests/fuzz/harnesses.h"

#include <filesystem>

#include "core/camera.h"
#include "core/curve.h"
#include "core/depth_io.h"
#include "core/r1_calibration.h"
#include "core/sequence.h"
#include "hw/depth_source.h"
#include "hw/fakenect_dump.h"
#include "hw/recorder.h"
#include "sim/devices/openni2_driver_content.h"
#include "sim/gltf_loader.h"
#include "sim/json_fields.h"
#include "sim/recipe.h"
#include "sim/scenegen/scenegen.h"
#include "sim/sensor_model.h"
#include "sim/trajectory.h"
#include "tests/fuzz/fuzz_input.h"
#include "tests/fuzz/seeds.h"
#include "tools/floorbench/detector_flags.h"
#include "tools/floorbench/frames.h"
#include "tools/floorbench/sweep_cells.h"

namespace floorbench::fuzz {
namespace {

using Bytes = const std::uint8_t*;

// The first byte picks one of `names` (an extension the reader dispatches on); the rest is the
// file.
template <std::size_t N>
bool OneFile(Bytes data, std::size_t size, const char* const (&names)[N],
             void (*read)(const std::string& path)) {
  if (size < 1) return false;
  const std::string path = WriteInput(data + 1, size - 1, names[data[0] % N]);
  return ReadsOrRefuses([&] { read(path); });
}

// The input as the file `name`, or as a folder whose first part is `name` (fuzz_input.h).
bool AsFile(Bytes data, std::size_t size, const char* name, void (*read)(const std::string& path)) {
  const std::string path = WriteInput(data, size, name);
  return ReadsOrRefuses([&] { read(path); });
}
bool AsFolder(Bytes data, std::size_t size, const char* name,
              void (*read)(const std::string& folder)) {
  const std::string folder = WriteFolder(data, size, name);
  return ReadsOrRefuses([&] { read(folder); });
}

// Depth frames as segment, calibrate and eval load them, with a sizeless --intrinsics file (so
// that small frames, which fuzz fast, are read whole).
bool DepthFrame(Bytes data, std::size_t size) {
  static const char* const kNames[] = {"frame.png", "frame.exr"};
  return OneFile(data, size, kNames, [](const std::string& path) {
    CameraIntrinsics k = KinectV1DepthIntrinsics();
    k.width = k.height = 0;
    cli::LoadFrame(path, &k, 1000.0, true);
  });
}

bool Intrinsics(Bytes data, std::size_t size) {
  static const char* const kNames[] = {"camera.yaml", "camera.json", "camera.yml"};
  return OneFile(data, size, kNames, [](const std::string& path) { ReadIntrinsics(path); });
}

bool Glb(Bytes data, std::size_t size) {
  return AsFile(data, size, "scene.glb", [](const std::string& path) { sim::LoadGltfScene(path); });
}

bool Gltf(Bytes data, std::size_t size) {
  return AsFolder(data, size, "scene.gltf",
                  [](const std::string& folder) { sim::LoadGltfScene(folder + "/scene.gltf"); });
}

bool SceneSpec(Bytes data, std::size_t size) {
  return AsFile(data, size, "room.json",
                [](const std::string& path) { sim::GenerateScene(sim::ReadSceneSpec(path), 1); });
}

bool Recipe(Bytes data, std::size_t size) {
  return AsFile(data, size, "recipe.json", [](const std::string& path) { sim::ReadRecipe(path); });
}

bool Rig(Bytes data, std::size_t size) {
  return AsFile(data, size, "rig.json", [](const std::string& path) { sim::ReadRig(path); });
}

bool Trajectory(Bytes data, std::size_t size) {
  return AsFile(data, size, "trajectory.json",
                [](const std::string& path) { sim::ReadTrajectory(path); });
}

// A sensor model and the distortion pattern it may name (a second part, pattern.png or .exr).
bool SensorModel(Bytes data, std::size_t size) {
  return AsFolder(data, size, "sensor.json",
                  [](const std::string& folder) { sim::ReadSensorModel(folder + "/sensor.json"); });
}

bool SweepSpec(Bytes data, std::size_t size) {
  return AsFile(data, size, "sweep.json", [](const std::string& path) {
    const cli::SweepGrid grid(cli::ReadSweepSpecFile(path), path);
    grid.CheckInputs(std::string(FLOORBENCH_SOURCE_DIR) + "/scenes");
  });
}

bool ReferenceCurve(Bytes data, std::size_t size) {
  static const char* const kNames[] = {"reference.json", "reference.yaml"};
  return OneFile(data, size, kNames, [](const std::string& path) { ReadReferenceCurve(path); });
}

bool R1(Bytes data, std::size_t size) {
  return AsFile(data, size, "r1.json", [](const std::string& path) { ReadR1(path); });
}

bool SequenceJson(Bytes data, std::size_t size) {
  return AsFile(data, size, "sequence.json", [](const std::string& path) {
    const Sequence sequence = ReadSequence(path);
    SequenceColourCamera(sequence, std::filesystem::path(path).parent_path().string());
  });
}

// A report's options (--options), applied to the report's method as segment would.
bool OptionsFile(Bytes data, std::size_t size) {
  return AsFile(data, size, "report.json", [](const std::string& path) {
    const std::vector<detectors::Override> overrides = cli::OptionsFileOverrides(path);
    const nlohmann::json report = sim::ReadJsonFile(path);
    const std::string method = report.value("method", nlohmann::json("a2")).is_string()
                                   ? report.value("method", std::string("a2"))
                                   : std::string("a2");
    if (method != "a1") cli::ConfigureDetector(method, overrides, "", 480);  // a1 needs a curve
  });
}

// A TUM RGB-D folder (depth.txt, rgb.txt and their frames), as segment, eval and homography list
// and pair it, and every listed depth frame read at TUM's scale.
bool TumFolder(Bytes data, std::size_t size) {
  return AsFolder(data, size, "depth.txt", [](const std::string& folder) {
    DepthReadOptions options;
    options.depth_scale = IsTumFolder(folder) ? 5000.0 : 1000.0;
    for (const std::string& frame : ListDepthFrames(folder)) ReadDepth(frame, options);
    if (std::filesystem::exists(folder + "/rgb.txt")) AssociateTumFrames(folder);
  });
}

// A dataset or recording folder served as a source (live --source dataset:, play): every frame.
bool FolderSource(Bytes data, std::size_t size) {
  return AsFolder(data, size, "recording.json", [](const std::string& folder) {
    const std::unique_ptr<hw::DepthSource> source = hw::OpenFolder(folder, {});
    hw::Frame frame;
    std::string message;
    while (source->Read(&frame, &message) == hw::ReadStatus::kFrame) {
    }
  });
}

bool FakenectDump(Bytes data, std::size_t size) {
  return AsFolder(data, size, "INDEX.txt",
                  [](const std::string& folder) { hw::CheckFakenectDump(folder); });
}

// The simulated OpenNI2 device's URI options (what follows floorbench-sim:).
bool SimDeviceUri(Bytes data, std::size_t size) {
  const std::string spec(reinterpret_cast<const char*>(data), size);
  return ReadsOrRefuses([&] { sim::ParseSimDeviceSpec(spec); });
}

}  // namespace

const std::vector<Harness>& Harnesses() {
  // One line per harness, `{"NAME", ...},`: tests/fuzz/CMakeLists.txt reads the names from here.
  static const std::vector<Harness> kHarnesses = {
      {"depth_frame", DepthFrame, DepthFrameSeeds},
      {"intrinsics", Intrinsics, IntrinsicsSeeds},
      {"glb", Glb, GlbSeeds},
      {"gltf", Gltf, GltfSeeds},
      {"scene_spec", SceneSpec, SceneSpecSeeds},
      {"recipe", Recipe, RecipeSeeds},
      {"rig", Rig, RigSeeds},
      {"trajectory", Trajectory, TrajectorySeeds},
      {"sensor_model", SensorModel, SensorModelSeeds},
      {"sweep_spec", SweepSpec, SweepSpecSeeds},
      {"reference_curve", ReferenceCurve, ReferenceCurveSeeds},
      {"r1", R1, R1Seeds},
      {"sequence", SequenceJson, SequenceSeeds},
      {"options_file", OptionsFile, OptionsFileSeeds},
      {"tum_folder", TumFolder, TumFolderSeeds},
      {"folder_source", FolderSource, FolderSourceSeeds},
      {"fakenect_dump", FakenectDump, FakenectDumpSeeds},
      {"sim_device_uri", SimDeviceUri, SimDeviceUriSeeds},
  };
  return kHarnesses;
}

const Harness* FindHarness(const std::string& name) {
  for (const Harness& h : Harnesses()) {
    if (name == h.name) return &h;
  }
  return nullptr;
}

}  // namespace floorbench::fuzz

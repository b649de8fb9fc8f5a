#include "tests/fuzz/seeds.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/camera.h"
#include "core/curve.h"
#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/r1_calibration.h"
#include "sim/sensor_model.h"
#include "tests/fuzz/fuzz_input.h"
#include "tools/floorbench/cli.h"

namespace floorbench::fuzz {
namespace {

namespace fs = std::filesystem;
using Files = std::vector<std::pair<std::string, std::string>>;

const fs::path& SeedFolder() {
  static const ProcessFolder folder("floorbench_seeds");
  return folder.path();
}

// What a writer writes to `name`, as bytes.
template <typename Write>
std::string Written(const std::string& name, Write&& write) {
  const std::string path = (SeedFolder() / name).string();
  write(path);
  return FileBytes(path);
}

std::string Prefixed(char first, const std::string& bytes) { return first + bytes; }

// A two-frame 80x60 rendering of the bundled wall scene (80x60 colour too: small inputs fuzz
// faster), and a recording of it
// served back through live: rendered once per process.
const fs::path& Dataset() {
  static const fs::path dir = [] {
    const fs::path out = SeedFolder() / "dataset";
    CameraIntrinsics k;
    k.width = 80, k.height = 60, k.fx = k.fy = 71.3, k.cx = 39.5, k.cy = 29.5;
    WriteIntrinsics(k, (SeedFolder() / "small.yaml").string());
    WriteTextAtomic(R"({"height_m": 0.6, "pitch_deg": 20, "rgb_camera": {"fx": 71.3, "fy": 71.3,
                        "cx": 39.5, "cy": 29.5, "width": 80, "height": 60}})",
                    (SeedFolder() / "rig.json").string());
    const int code =
        cli::Run({"render", "--scene", std::string(FLOORBENCH_SOURCE_DIR) + "/scenes/wall_only.glb",
                  "--frames", "2", "--intrinsics", (SeedFolder() / "small.yaml").string(), "--rig",
                  (SeedFolder() / "rig.json").string(), "--out", out.string()});
    if (code != 0) Abort("seed dataset", "floorbench render failed");
    return out;
  }();
  return dir;
}

const fs::path& Recording() {
  static const fs::path dir = [] {
    const fs::path out = SeedFolder() / "recording";
    const int code = cli::Run({"live", "--source", "dataset:" + Dataset().string(), "--method",
                               "plane", "--record", out.string()});
    if (code != 0) Abort("seed recording", "floorbench live --record failed");
    return out;
  }();
  return dir;
}

// Files of `folder` whose names pass `keep`, with `first` (the harness's main file, written under
// the harness's name for it) first and unnamed; with `first` empty, the first part is empty.
Files FilesOf(const fs::path& folder, const std::string& first, bool (*keep)(const std::string&)) {
  Files files = {{"", ""}};
  for (auto& [name, bytes] : FolderFiles(folder.string())) {
    if (name == first) {
      files[0].second = bytes;
    } else if (keep(name)) {
      files.emplace_back(name, bytes);
    }
  }
  return files;
}

bool NoLabels(const std::string& name) { return name.rfind("labels/", 0) != 0; }

}  // namespace

// Small frames (64x48): a crop of the real Kinect frame kept in tests/data, and a float ramp.
Seeds DepthFrameSeeds() {
  const cv::Mat real =
      ReadImage(std::string(FLOORBENCH_SOURCE_DIR) + "/tests/data/cape_tunnel/depth_0.png");
  const cv::Mat crop = real(cv::Rect(real.cols / 2 - 32, real.rows - 48, 64, 48)).clone();
  cv::Mat1f ramp(48, 64);
  for (int r = 0; r < ramp.rows; ++r) ramp.row(r).setTo(0.8 + 0.05 * (47 - r));
  return {
      Prefixed('\0', Written("crop.png", [&](const std::string& p) { WriteImageFile(crop, p); })),
      Prefixed('\1', Written("ramp.exr", [&](const std::string& p) { WriteImageFile(ramp, p); }))};
}

Seeds IntrinsicsSeeds() {
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  return {Prefixed('\0', Written("k.yaml", [&](const std::string& p) { WriteIntrinsics(k, p); })),
          Prefixed('\1', Written("k.json", [&](const std::string& p) { WriteIntrinsics(k, p); })),
          Prefixed('\2', RepoFile("tests/data/cape_tunnel/calib_params.xml"))};
}

Seeds GlbSeeds() {
  Seeds seeds;
  for (const char* name : {"wall_only", "ramp", "checkerboard_floor", "stairs_down"}) {
    seeds.push_back(RepoFile(std::string("scenes/") + name + ".glb"));
  }
  return seeds;
}

// The bundled .glb scenes as .gltf: JSON with the binary chunk as scene.bin and each embedded
// image as its own file, as exporters write them.
Seeds GltfSeeds() {
  Seeds seeds;
  for (const char* name : {"wall_only", "checkerboard_floor"}) {
    const std::string glb = RepoFile(std::string("scenes/") + name + ".glb");
    auto u32 = [&](std::size_t at) {
      std::uint32_t v;
      std::memcpy(&v, glb.data() + at, 4);
      return v;
    };
    const std::uint32_t json_length = u32(12);
    nlohmann::json j = nlohmann::json::parse(glb.substr(20, json_length));
    const std::string bin = glb.substr(20 + json_length + 8, u32(20 + json_length));
    Files files = {{"", ""}, {"scene.bin", bin}};
    j["buffers"][0]["uri"] = "scene.bin";
    int i = 0;
    for (nlohmann::json& image : j.value("images", nlohmann::json::array())) {
      const nlohmann::json& view = j["bufferViews"][image["bufferView"].get<int>()];
      const std::string file = "texture" + std::to_string(i++) + ".png";
      files.emplace_back(file,
                         bin.substr(view.value("byteOffset", 0), view["byteLength"].get<int>()));
      image = {{"uri", file}};
    }
    if (j.contains("images")) j["images"] = j.value("images", nlohmann::json::array());
    files[0].second = j.dump(1);
    seeds.push_back(Pack(files));
  }
  return seeds;
}

Seeds SceneSpecSeeds() {
  return {RepoFile("scenes/wall_only.json"), RepoFile("scenes/office.json"),
          RepoFile("scenes/stairs_down.json")};
}

Seeds RecipeSeeds() {
  return {RepoFile("scenes/recipes/dataset1.json"), RepoFile("scenes/recipes/dataset4.json"),
          RepoFile("scenes/recipes/dataset2_both.json"),
          RepoFile("scenes/recipes/mono_turns.json")};
}

// The examples of docs/formats.md.
Seeds RigSeeds() {
  return {R"({"height_m": 0.6, "pitch_deg": 20, "roll_deg": 0, "yaw_offset_deg": 0,
 "rgb_camera": {"fx": 525, "fy": 525, "cx": 319.5, "cy": 239.5, "width": 640, "height": 480,
                "offset_m": [0.025, 0, 0], "rotation_deg": [0, 0, 0], "ambient_lux": 50,
                "shadows": true, "supersample": 2, "exposure": 0, "noise_sigma": 2}})"};
}

Seeds TrajectorySeeds() {
  return {
      R"({"type": "static", "poses": [{"x": 0, "z": 0, "yaw": 0}, {"x": 1, "z": 2, "yaw": 90}]})",
      R"({"type": "waypoints", "waypoints": [[0, 0], [0, 3], [2, 4]], "speed_mps": 0.5, "fps": 30,
 "disturbance": {"pitch_amplitude_deg": 3, "roll_amplitude_deg": 8, "frequency_hz": 0.7,
                 "pitch_walk_deg": 0.3, "roll_walk_deg": 0.5, "max_walk_deg": 20, "seed": 1}})"};
}

// The sensor model a rendered dataset records, as a file; and one with a distortion pattern.
Seeds SensorModelSeeds() {
  nlohmann::json sensor =
      nlohmann::json::parse(FileBytes((Dataset() / "sequence.json").string()))["sensor"];
  sensor.erase("name");
  const std::string pattern = Written("pattern.png", [](const std::string& p) {
    sim::WriteDistortionPattern(sim::HerreraPattern(64, 48), p);
  });
  nlohmann::json distorted = sensor;
  distorted["distortion"] = "pattern.png";
  return {sensor.dump(1), Pack({{"", distorted.dump(1)}, {"pattern.png", pattern}})};
}

Seeds SweepSpecSeeds() {
  return {R"({"name": "rig", "frames": 5, "scale": 0.5, "seed": 1, "sensor": "kinect",
 "axes": {"scene": ["office", "lab_clutter"], "height_m": [0.3, 0.6, 0.9],
          "pitch_deg": [10, 20, 30], "roll_deg": [0, 10], "noise_scale": [1, 2],
          "method": ["a1", "a2", "a3", "vdisp", "plane"], "threshold": [null, 0.05],
          "plane.sample_stride_px": [4, 8, 16], "a2.refit_on_ground": [true, false]},
 "set": {"a3.angle_step_deg": 1}})"};
}

Seeds ReferenceCurveSeeds() {
  ReferenceCurve ref;
  ref.curve = {2.31, -0.0022, 7.9, -0.0151};
  ref.rms_m = 0.012, ref.width = 640, ref.height = 480, ref.source = "ground_only.png";
  auto write = [&](const std::string& p) { WriteReferenceCurve(ref, p); };
  return {Prefixed('\0', Written("ref.json", write)), Prefixed('\1', Written("ref.yaml", write))};
}

Seeds R1Seeds() {
  const LevelRotation r1 = LevelRotation::FromAngles(25.0, -1.5, 0.6);
  return {Written("r1.json", [&](const std::string& p) { WriteR1(r1, p); })};
}

Seeds SequenceSeeds() { return {FileBytes((Dataset() / "sequence.json").string())}; }

Seeds OptionsFileSeeds() {
  return {R"({"file": "frame.png", "method": "plane", "status": "ok",
 "options": {"threshold": {"mode": "sensor", "constant": 0.03, "floor_m": 0.005},
             "sample_stride_px": 8, "max_iterations": 300, "confidence": 0.999, "seed": 1}})",
          R"({"method": "a2", "options": {"threshold": {"mode": "auto", "sigmas": 4}}})"};
}

// The rendered dataset as TUM RGB-D lists it: timestamped depth.txt and rgb.txt.
Seeds TumFolderSeeds() {
  Files files = {{"",
                  "# depth maps\n1305031102.160407 depth/000000.png\n"
                  "1305031102.194330 depth/000001.png\n"},
                 {"rgb.txt",
                  "# color images\n1305031102.175304 rgb/000000.png\n"
                  "1305031102.211214 rgb/000001.png\n"}};
  for (auto& [name, bytes] : FolderFiles(Dataset().string())) {
    if (name.rfind("depth/", 0) == 0 || name.rfind("rgb/", 0) == 0) files.emplace_back(name, bytes);
  }
  return {Pack(files)};
}

Seeds FolderSourceSeeds() {
  return {Pack(FilesOf(Dataset(), "", NoLabels)),  // every file named, sequence.json among them
          Pack(FilesOf(Recording(), "recording.json", NoLabels))};
}

// A dump as fakenect's record writes it: sizes given, contents left to the fuzzer.
Seeds FakenectDumpSeeds() {
  const std::string depth_size = std::to_string(18 + 640 * 480 * 2);
  const std::string rgb_size = std::to_string(16 + 640 * 480 * 3);
  return {Pack({{"",
                 "a-1.000000-0.dump\nr-1.010000-1000.ppm\nd-1.020000-2000.pgm\n"
                 "d-1.053333-3000.pgm\n"},
                {"a-1.000000-0.dump", std::string(20, '\0')},
                {"r-1.010000-1000.ppm " + rgb_size, "P6 640 480 255\n"},
                {"d-1.020000-2000.pgm " + depth_size, "P5 640 480 65535\n"},
                {"d-1.053333-3000.pgm " + depth_size, "P5 640 480 65535\n"}})};
}

Seeds SimDeviceUriSeeds() {
  return {"dataset=/data/run1,fps=30,drop_after=5,loop=0,colour=1",
          "recipe=dataset1,scenes=/opt/scenes,max_frames=3,scale=0.25,fps=15"};
}

}  // namespace floorbench::fuzz

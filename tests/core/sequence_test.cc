// ReadSequence on hand-written sequence.json files: a minimal good one, and every kind of bad
// input giving an InputError that names the file and the field.
#include "core/sequence.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/types.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench {
namespace {

constexpr char kIdentity[] = "[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]";

// One shot with an RGB camera and two frames, as sim/dataset.cc writes them (fewer keys).
std::string GoodSequence() {
  const std::string frame =
      R"({"index": INDEX, "shot": 0, "robot": {"x_m": 0.5, "z_m": -1, "yaw_deg": 90},
          "pitch_deg": 20.5, "roll_deg": -3, "world_from_camera": [-1, 0, 0, 0.5, 0, -0.9, 0.4,
          0.6, 0, 0.4, 0.9, -1, 0, 0, 0, 1], "world_from_rgb": )" +
      std::string(kIdentity) +
      R"(, "ground_plane_in_camera": {"up": [0, -0.9, 0.4], "height_m": 0.6,
          "inverse_depth": [0, 0.0026, 0.55]}})";
  auto numbered = [&](const std::string& index) {
    std::string f = frame;
    f.replace(f.find("INDEX"), 5, index);
    return f;
  };
  return R"({"format": "floorbench-sequence/1", "scene": "office", "seed": 4000000000,
  "depth_camera": {"fx": 580.0, "fy": 581.5, "cx": 319.5, "cy": 239.5, "width": 640,
                   "height": 480},
  "rig": {"height_m": 0.6}, "sensor": {"name": "kinect", "baseline_m": 0.075}, "floor_y": 0.25,
  "labels": {"0": "invalid", "1": "ground", "2": "obstacle", "3": "drop_off"},
  "shots": [{"scene": "office", "floor_y": 0.25,
             "rig": {"height_m": 0.6, "pitch_deg": 20, "roll_deg": 0, "yaw_offset_deg": 0},
             "first_frame": 0, "frames": 2,
             "rgb_camera": {"fx": 525, "fy": 525, "cx": 159.5, "cy": 119.5, "width": 320,
                            "height": 240, "exposure_used": 0.125, "lights": "default",
                            "depth_from_rgb": [1, 0, 0, 0.025, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0,
                                               1]}}],
  "frames": [)" +
         numbered("0") + ", " + numbered("1") + "]}\n";
}

// `text` with its first `from` replaced by `to`.
std::string Replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

class SequenceTest : public test::TempDirTest {
 protected:
  // ReadSequence must fail on `text` with a message naming the file and each of `parts`.
  void ExpectInputError(const std::string& name, const std::string& text,
                        const std::vector<std::string>& parts) {
    const std::string path = WriteText(name, text);
    ExpectInputErrorAt(path, parts);
  }
  static void ExpectInputErrorAt(const std::string& path, const std::vector<std::string>& parts) {
    try {
      ReadSequence(path);
      ADD_FAILURE() << "no InputError for " << path;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
      for (const std::string& part : parts) EXPECT_NE(what.find(part), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
};

TEST_F(SequenceTest, ReadsEveryField) {
  const Sequence s = ReadSequence(WriteText("sequence.json", GoodSequence()));
  EXPECT_EQ(s.format, kSequenceFormat);
  EXPECT_EQ(s.scene, "office");
  EXPECT_EQ(s.seed, 4000000000u);  // beyond int: seeds are uint32
  EXPECT_EQ(s.sensor, "kinect");
  EXPECT_EQ(s.floor_y, 0.25);
  EXPECT_EQ(s.depth_camera.fx, 580.0);
  EXPECT_EQ(s.depth_camera.fy, 581.5);
  EXPECT_EQ(s.depth_camera.width, 640);
  EXPECT_EQ(s.depth_camera.height, 480);
  ASSERT_EQ(s.shots.size(), 1u);
  EXPECT_EQ(s.shots[0].frames, 2);
  EXPECT_EQ(s.shots[0].rig.pitch_deg, 20);
  ASSERT_TRUE(s.shots[0].rgb_camera.has_value());
  EXPECT_EQ(s.shots[0].rgb_camera->intrinsics.width, 320);
  EXPECT_EQ(s.shots[0].rgb_camera->intrinsics.cx, 159.5);
  EXPECT_EQ(s.shots[0].rgb_camera->exposure_used, 0.125);
  EXPECT_EQ(s.shots[0].rgb_camera->depth_from_rgb.translation(), Eigen::Vector3d(0.025, 0, 0));
  ASSERT_EQ(s.frames.size(), 2u);
  EXPECT_EQ(s.frames[1].index, 1);
  EXPECT_EQ(s.frames[1].shot, 0);
  EXPECT_EQ(s.frames[0].robot.yaw_deg, 90);
  EXPECT_EQ(s.frames[0].pitch_deg, 20.5);
  // Row-major: the fourth number of the first row is x of the translation.
  EXPECT_EQ(s.frames[0].world_from_camera.translation(), Eigen::Vector3d(0.5, 0.6, -1));
  EXPECT_EQ(s.frames[0].world_from_camera.matrix()(1, 2), 0.4);
  ASSERT_TRUE(s.frames[0].world_from_rgb.has_value());
  EXPECT_EQ(s.frames[0].ground_plane_in_camera.inverse_depth, Eigen::Vector3d(0, 0.0026, 0.55));
}

TEST_F(SequenceTest, RgbIsOptional) {
  std::string text = GoodSequence();
  text = Replaced(text, R"("rgb_camera")", R"("rgb_camera_gone")");
  while (text.find(R"("world_from_rgb")") != std::string::npos) {
    text = Replaced(text, R"("world_from_rgb")", R"("world_from_rgb_gone")");
  }
  const Sequence s = ReadSequence(WriteText("sequence.json", text));
  EXPECT_FALSE(s.shots[0].rgb_camera.has_value());
  EXPECT_FALSE(s.frames[0].world_from_rgb.has_value());
}

TEST_F(SequenceTest, OlderDatasetsHaveNoRgbTruthAndColourFrames) {
  const Sequence s = ReadSequence(WriteText("sequence.json", GoodSequence()));
  EXPECT_FALSE(s.rgb_truth);
  ASSERT_TRUE(s.shots[0].rgb_camera.has_value());
  EXPECT_FALSE(s.shots[0].rgb_camera->grey);
}

// What sim/dataset.cc writes since the RGB camera has its own truth, and grey frames on request.
std::string WithRgbTruth(const std::string& text, const std::string& truth = "true") {
  return Replaced(Replaced(text, R"("seed": 4000000000,)",
                           R"("seed": 4000000000, "rgb_truth": )" + truth + ","),
                  R"("exposure_used": 0.125,)", R"("exposure_used": 0.125, "grey": true,)");
}

TEST_F(SequenceTest, ReadsRgbTruthAndGrey) {
  const Sequence s = ReadSequence(WriteText("sequence.json", WithRgbTruth(GoodSequence())));
  EXPECT_TRUE(s.rgb_truth);
  ASSERT_TRUE(s.shots[0].rgb_camera.has_value());
  EXPECT_TRUE(s.shots[0].rgb_camera->grey);
  const Sequence colour =
      ReadSequence(WriteText("colour.json", Replaced(WithRgbTruth(GoodSequence(), "false"),
                                                     R"("grey": true)", R"("grey": false)")));
  EXPECT_FALSE(colour.rgb_truth);
  EXPECT_FALSE(colour.shots[0].rgb_camera->grey);
}

TEST_F(SequenceTest, BadRgbTruthNamesTheField) {
  ExpectInputError("truth_number.json", WithRgbTruth(GoodSequence(), "2"),
                   {"rgb_truth", "true or false"});
  ExpectInputError("truth_text.json", WithRgbTruth(GoodSequence(), R"("yes")"),
                   {"rgb_truth", "true or false"});
  ExpectInputError("grey_text.json",
                   Replaced(WithRgbTruth(GoodSequence()), R"("grey": true)", R"("grey": "no")"),
                   {"shots[0].rgb_camera.grey", "true or false"});
  // Truth of an RGB camera the file does not describe.
  ExpectInputError("truth_no_camera.json",
                   Replaced(WithRgbTruth(GoodSequence()), R"("rgb_camera")", R"("camera")"),
                   {"shots[0]", "no rgb_camera", "rgb_truth"});
  const std::string text = WithRgbTruth(GoodSequence());
  const std::size_t second = text.find(R"("world_from_rgb")", text.find(R"("index": 1)"));
  ASSERT_NE(second, std::string::npos);
  std::string one_pose_short = text;
  one_pose_short.replace(second, 16, R"("world_from_rgx")");
  ExpectInputError("truth_no_pose.json", one_pose_short,
                   {"frames[1]", "no world_from_rgb", "rgb_truth"});
}

TEST_F(SequenceTest, BadInputNamesTheFileAndTheField) {
  ExpectInputErrorAt(Path("missing.json"), {"not found"});
  ExpectInputError("corrupt.json", R"({"format": "floorbench-sequence/1", "frames": [)",
                   {"not a valid JSON object", "line 1"});
  ExpectInputError("array.json", "[1, 2]", {"not a valid JSON object"});
  ExpectInputError("format.json",
                   Replaced(GoodSequence(), "floorbench-sequence/1", "floorbench-sequence/0"),
                   {"format", "floorbench-sequence/0"});
  ExpectInputError("no_format.json", Replaced(GoodSequence(), R"("format")", R"("formt")"),
                   {"format", "missing"});
  ExpectInputError("no_fx.json", Replaced(GoodSequence(), R"("fx": 580.0, )", ""),
                   {"depth_camera.fx", "missing"});
  ExpectInputError("text_width.json",
                   Replaced(GoodSequence(), R"("width": 640)", R"("width": "a")"),
                   {"depth_camera.width", "number"});
  ExpectInputError("zero_fx.json", Replaced(GoodSequence(), R"("fx": 580.0)", R"("fx": 0)"),
                   {"depth_camera", "fx"});
  ExpectInputError("rgb_height.json",
                   Replaced(GoodSequence(), R"("height": 240, )", R"("height": 24.5, )"),
                   {"shots[0].rgb_camera.height", "whole number"});
  ExpectInputError(
      "short_matrix.json",
      Replaced(GoodSequence(), R"("depth_from_rgb": [1, 0, 0, 0.025, )", R"("depth_from_rgb": [)"),
      {"shots[0].rgb_camera.depth_from_rgb", "16 numbers"});
  ExpectInputError(
      "pose.json",
      Replaced(GoodSequence(), R"("world_from_camera": [)", R"("world_from_camera": ["x", )"),
      {"frames[0].world_from_camera"});
  ExpectInputError("shot.json",
                   Replaced(GoodSequence(), R"("index": 1, "shot": 0)", R"("index": 1, "shot": 1)"),
                   {"frames[1].shot", "1 shots"});
  ExpectInputError("no_up.json", Replaced(GoodSequence(), R"("up": )", R"("down": )"),
                   {"frames[0].ground_plane_in_camera.up", "missing"});
  ExpectInputError("shots.json", Replaced(GoodSequence(), R"("shots": [)", R"("shots": 3, "x": [)"),
                   {"shots", "array"});
}

}  // namespace
}  // namespace floorbench

// The OpenNI2 source through the real libOpenNI2 with the simulated Kinect driver
// (libFloorbenchSimDevice.so), run by with_sim_openni2.sh under an OpenNI.ini naming the build's
// drivers folder. Frames are checked bit for bit against a dataset rendered here.
#include <OpenNI.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/depth_io.h"
#include "core/sequence.h"
#include "core/types.h"
#include "hw/depth_source.h"
#include "sim/live_renderer.h"
#include "sim/recipe.h"
#include "tests/testing/images.h"

namespace floorbench::hw {
namespace {

namespace fs = std::filesystem;

const std::string kScenes = FLOORBENCH_SCENES_DIR;
constexpr char kRecipe[] = "dataset1";
constexpr int kFrames = 8;

// The dataset every test serves, rendered once; FLOORBENCH_SIM_DEVICE names it before OpenNI2
// initialises, for Device::open(ANY_DEVICE).
class SimDataset : public ::testing::Environment {
 public:
  static const std::string& Dir() { return dir_; }
  static const Sequence& Seq() { return seq_; }
  static const cv::Mat1w& Depth(int i) { return depth_[i % kFrames]; }
  static const cv::Mat3b& Colour(int i) { return colour_[i % kFrames]; }

  void SetUp() override {
    dir_ =
        (fs::temp_directory_path() / ("floorbench_openni2_" + std::to_string(::getpid()))).string();
    fs::create_directories(dir_);
    sim::Recipe recipe = sim::ReadRecipe(sim::RecipePath(kRecipe, kScenes));
    recipe.ground_only = false;
    sim::MakeOptions options;
    options.scenes_dir = kScenes;
    options.max_frames = kFrames;
    sim::MakeDataset(recipe, options, dir_);
    seq_ = ReadSequence(dir_ + "/sequence.json");
    for (int i = 0; i < kFrames; ++i) {
      depth_.push_back(ReadDepthCounts(dir_ + "/depth/" + FrameFileName(i)));
      colour_.push_back(cv::imread(dir_ + "/rgb/" + FrameFileName(i), cv::IMREAD_COLOR));
    }
    ::setenv("FLOORBENCH_SIM_DEVICE", ("dataset=" + dir_ + ",fps=31").c_str(), 1);
  }
  void TearDown() override { fs::remove_all(dir_); }

 private:
  static inline std::string dir_;
  static inline Sequence seq_;
  static inline std::vector<cv::Mat1w> depth_;
  static inline std::vector<cv::Mat3b> colour_;
};

[[maybe_unused]] const auto* const kEnvironment =
    ::testing::AddGlobalTestEnvironment(new SimDataset);

std::string Uri(const std::string& extra = "") {
  return "floorbench-sim:dataset=" + SimDataset::Dir() + extra;
}

// Reads `count` frames, failing the test on anything else.
std::vector<Frame> ReadFrames(DepthSource& source, int count) {
  std::vector<Frame> frames;
  for (int i = 0; i < count; ++i) {
    Frame f;
    std::string message;
    const ReadStatus status = source.Read(&f, &message);
    EXPECT_EQ(status, ReadStatus::kFrame) << message;
    if (status != ReadStatus::kFrame) break;
    frames.push_back(f);
  }
  return frames;
}

// Every frame is dataset frame (source_index - 1) mod n, depth and colour, bit for bit.
void ExpectDatasetFrames(const std::vector<Frame>& frames, bool colour) {
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Frame& f = frames[i];
    SCOPED_TRACE("frame " + std::to_string(f.source_index));
    ASSERT_GE(f.source_index, 1);
    EXPECT_TRUE(
        test::SameImage(f.depth_mm, SimDataset::Depth(static_cast<int>(f.source_index - 1))));
    if (colour) {
      EXPECT_TRUE(
          test::SameImage(f.colour, SimDataset::Colour(static_cast<int>(f.source_index - 1))));
    }
    EXPECT_EQ(f.index, static_cast<int>(i));
    if (i > 0) {
      EXPECT_GT(f.timestamp_s, frames[i - 1].timestamp_s);
      EXPECT_GT(f.source_index, frames[i - 1].source_index);
    }
  }
}

TEST(OpenNI2SimTest, ServesTheDatasetBitForBit) {
  auto source = OpenOpenNI2(Uri(), {});
  const SourceInfo& info = source->Info();
  EXPECT_EQ(info.kind, "openni2");
  EXPECT_EQ(info.fps, 30);
  EXPECT_EQ(info.frames, -1);
  EXPECT_EQ(info.intrinsics_from, "device");
  const CameraIntrinsics& truth = SimDataset::Seq().depth_camera;
  EXPECT_NEAR(info.depth_intrinsics.fx, truth.fx, 1e-6);
  EXPECT_NEAR(info.depth_intrinsics.fy, truth.fx, 1e-6);
  EXPECT_DOUBLE_EQ(info.depth_intrinsics.cx, 319.5);
  EXPECT_DOUBLE_EQ(info.depth_intrinsics.cy, 239.5);
  EXPECT_EQ(info.depth_intrinsics.width, 640);
  EXPECT_EQ(info.depth_intrinsics.height, 480);
  ASSERT_TRUE(info.colour_intrinsics.has_value());
  EXPECT_FALSE(info.colour_registered);  // the simulated Kinect registers nothing

  // More than the dataset holds: the device loops.
  const std::vector<Frame> frames = ReadFrames(*source, kFrames + 4);
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(kFrames + 4));
  ExpectDatasetFrames(frames, true);
  EXPECT_GT(frames.back().source_index, kFrames);
  for (const Frame& f : frames) {  // the device clock: frame k at k / 30 s
    EXPECT_NEAR(f.timestamp_s, f.source_index / 30.0, 1e-6);
  }
  // Mirroring is off: the served frame is not its own mirror image, and equals the PNG.
  cv::Mat1w flipped;
  cv::flip(frames[0].depth_mm, flipped, 1);
  EXPECT_FALSE(test::SameImage(flipped, frames[0].depth_mm));
}

TEST(OpenNI2SimTest, WithoutColourServesDepthOnly) {
  SourceOptions options;
  options.colour = false;
  auto source = OpenOpenNI2(Uri(), options);
  EXPECT_FALSE(source->Info().colour_intrinsics.has_value());
  const std::vector<Frame> frames = ReadFrames(*source, 3);
  ExpectDatasetFrames(frames, false);
  for (const Frame& f : frames) EXPECT_TRUE(f.colour.empty());
}

TEST(OpenNI2SimTest, HalfResolutionModeSubsamples) {
  SourceOptions options;
  options.width = 320;
  options.height = 240;
  options.colour = false;
  auto source = OpenOpenNI2(Uri(), options);
  EXPECT_NEAR(source->Info().depth_intrinsics.fx, SimDataset::Seq().depth_camera.fx / 2, 1e-6);
  const std::vector<Frame> frames = ReadFrames(*source, 2);
  ASSERT_FALSE(frames.empty());
  const cv::Mat1w& full = SimDataset::Depth(static_cast<int>(frames[0].source_index - 1));
  ASSERT_EQ(frames[0].depth_mm.size(), cv::Size(320, 240));
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) ASSERT_EQ(frames[0].depth_mm(y, x), full(2 * y, 2 * x));
  }
}

TEST(OpenNI2SimTest, AnyDeviceIsTheOneTheEnvironmentNames) {
  SourceOptions options;
  options.fps = 31;
  auto source = OpenOpenNI2("", options);
  EXPECT_EQ(source->Info().name, Uri(",fps=31"));
  EXPECT_EQ(source->Info().fps, 31);
  ExpectDatasetFrames(ReadFrames(*source, 3), true);
}

TEST(OpenNI2SimTest, RecordsAnOniThatPlaysBackBitForBit) {
  const std::string oni = SimDataset::Dir() + "/capture.oni";
  std::vector<Frame> served;
  // 10 fps: a depth frame waits two frame periods for its colour frame, and at 30 fps a loaded
  // machine (the TSan build beside other tests) renders some colour frames later than 67 ms.
  constexpr int kFps = 10;
  {
    SourceOptions options;
    options.fps = kFps;
    auto source = OpenOpenNI2(Uri(",fps=" + std::to_string(kFps)), options);
    ReadFrames(*source, 2);
    source->StartOniRecording(oni);
    served = ReadFrames(*source, 10);
    source->StopOniRecording();
  }
  ASSERT_EQ(served.size(), 10u);
  auto playback = OpenOniFile(oni, {});
  const SourceInfo& info = playback->Info();
  EXPECT_EQ(info.kind, "oni");
  ASSERT_GE(info.frames, 9);
  EXPECT_EQ(info.intrinsics_from, "device");  // the zero plane is recorded in the .oni
  EXPECT_NEAR(info.depth_intrinsics.fx, SimDataset::Seq().depth_camera.fx, 1e-6);

  std::vector<Frame> played;
  Frame f;
  std::string message;
  ReadStatus status;
  while ((status = playback->Read(&f, &message)) == ReadStatus::kFrame) played.push_back(f);
  EXPECT_EQ(status, ReadStatus::kEnd) << message;
  ASSERT_EQ(played.size(), static_cast<std::size_t>(info.frames));
  Frame after;
  EXPECT_EQ(playback->Read(&after, &message), ReadStatus::kEnd);

  // The device frame the recording starts with: the one whose dataset frame played frame 1 is.
  std::int64_t k0 = -1;
  for (std::int64_t k = served.front().source_index - 2; k <= served.front().source_index + 1; ++k)
    if (k >= 1 && test::SameImage(played[0].depth_mm, SimDataset::Depth(static_cast<int>(k - 1))))
      k0 = k;
  ASSERT_GE(k0, 1);
  for (std::size_t j = 0; j < played.size(); ++j) {
    SCOPED_TRACE("played " + std::to_string(j));
    const int k = static_cast<int>(k0 + j);
    EXPECT_TRUE(test::SameImage(played[j].depth_mm, SimDataset::Depth(k - 1)));
    EXPECT_TRUE(test::SameImage(played[j].colour, SimDataset::Colour(k - 1)));
    // Recorded timestamps start at 0 and keep the device clock's steps.
    EXPECT_NEAR(played[j].timestamp_s, (k - k0) / static_cast<double>(kFps), 2e-6);
    if (j > 0) {
      EXPECT_GT(played[j].timestamp_s, played[j - 1].timestamp_s);
    }
  }
  // Every frame served while recording is in the recording, the same bit for bit.
  for (const Frame& s : served) {
    if (s.source_index < k0) continue;
    const std::size_t j = static_cast<std::size_t>(s.source_index - k0);
    ASSERT_LT(j, played.size()) << s.source_index;
    EXPECT_TRUE(test::SameImage(played[j].depth_mm, s.depth_mm)) << s.source_index;
    EXPECT_TRUE(test::SameImage(played[j].colour, s.colour)) << s.source_index;
  }
}

TEST(OpenNI2SimTest, UnpluggedCableIsLost) {
  SourceOptions options;
  options.colour = false;
  auto source = OpenOpenNI2(Uri(",drop_after=5"), options);
  int frames = 0;
  Frame f;
  std::string message;
  ReadStatus status;
  while ((status = source->Read(&f, &message)) == ReadStatus::kFrame && frames < 20) ++frames;
  EXPECT_EQ(status, ReadStatus::kLost);
  EXPECT_LE(frames, 5);
  EXPECT_GE(frames, 1);
  EXPECT_NE(message.find("disconnected after"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

TEST(OpenNI2SimTest, NoLoopEndsAsUnplugged) {
  SourceOptions options;
  options.colour = false;
  options.fps = 120;
  auto source = OpenOpenNI2(Uri(",loop=0,fps=120"), options);
  Frame f;
  std::string message;
  std::int64_t last = 0;
  ReadStatus status;
  while ((status = source->Read(&f, &message)) == ReadStatus::kFrame) last = f.source_index;
  EXPECT_EQ(status, ReadStatus::kLost) << message;
  EXPECT_GE(last, 1);
  EXPECT_LE(last, kFrames);
}

TEST(OpenNI2SimTest, UnsupportedModeListsTheOffered) {
  SourceOptions options;
  options.width = 1280;
  options.height = 1024;
  try {
    OpenOpenNI2(Uri(), options);
    FAIL() << "opened 1280x1024";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("640x480@30"), std::string::npos) << m;
    EXPECT_NE(m.find("1280x1024"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(OpenNI2SimTest, BadUrisAreInputErrors) {
  for (const std::string& uri :
       {std::string("floorbench-sim:dataset=/no/such/folder"), std::string("floorbench-sim:"),
        std::string("floorbench-sim:nonsense"), Uri(",fps=fast"), Uri(",colour=2"),
        std::string("no-such-device")}) {
    SCOPED_TRACE(uri);
    ::testing::internal::CaptureStderr();
    try {
      OpenOpenNI2(uri, {});
      ADD_FAILURE() << "opened";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(uri), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
    // The driver's reason reaches the client through OpenNI2's extended error only.
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  }
}

// A copy of the test dataset's sequence.json and depth/ (and rgb/), for tests that change it.
std::string CopyDataset(const std::string& name, bool rgb) {
  const fs::path from(SimDataset::Dir()), to = from / name;
  fs::create_directories(to);
  fs::copy_file(from / "sequence.json", to / "sequence.json");
  fs::copy(from / "depth", to / "depth", fs::copy_options::recursive);
  if (rgb) fs::copy(from / "rgb", to / "rgb", fs::copy_options::recursive);
  return to.string();
}

// The driver serves frames of the camera's size only: a frame of another size is refused when
// the dataset loads, naming the file, and is never read out of bounds.
TEST(OpenNI2SimTest, WrongSizeFrameIsRefusedAtOpen) {
  for (const std::string sub : {"depth", "rgb"}) {
    SCOPED_TRACE(sub);
    const std::string dir = CopyDataset("wrong_size_" + sub, true);
    const std::string bad = dir + "/" + sub + "/" + FrameFileName(3);
    if (sub == "depth") {
      ASSERT_TRUE(cv::imwrite(bad, cv::Mat1w(240, 320, std::uint16_t{1000})));
    } else {
      ASSERT_TRUE(cv::imwrite(bad, cv::Mat3b(240, 320, cv::Vec3b(10, 20, 30))));
    }
    const std::string uri = "floorbench-sim:dataset=" + dir;
    try {
      OpenOpenNI2(uri, {});
      ADD_FAILURE() << "opened";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(uri), std::string::npos) << m;
      EXPECT_NE(m.find(bad + ": 320x240"), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
}

// As the dataset source: colour only from colour frames, so none without rgb/ or with grey ones.
TEST(OpenNI2SimTest, NoColourStreamWithoutColourFrames) {
  const std::string no_rgb = CopyDataset("no_rgb", false);
  const std::string grey = SimDataset::Dir() + "/grey";
  fs::create_directories(grey);
  sim::Recipe recipe = sim::ReadRecipe(sim::RecipePath(kRecipe, kScenes));
  recipe.ground_only = false;
  recipe.rgb_grey = true;
  sim::MakeOptions make;
  make.scenes_dir = kScenes;
  make.max_frames = 2;
  make.scale = 0.25;  // 160x120: quick
  sim::MakeDataset(recipe, make, grey);
  ASSERT_TRUE(fs::is_directory(grey + "/rgb"));
  const Sequence seq = ReadSequence(grey + "/sequence.json");
  ASSERT_TRUE(seq.shots.at(0).rgb_camera && seq.shots[0].rgb_camera->grey);

  for (const auto& [dir, size] :
       {std::pair(no_rgb, cv::Size(640, 480)), std::pair(grey, cv::Size(160, 120))}) {
    SCOPED_TRACE(dir);
    SourceOptions options;  // colour asked for
    options.width = size.width;
    options.height = size.height;
    auto source = OpenOpenNI2("floorbench-sim:dataset=" + dir, options);
    EXPECT_FALSE(source->Info().colour_intrinsics.has_value());
    EXPECT_FALSE(source->Info().colour_registered);
    const std::vector<Frame> frames = ReadFrames(*source, 2);
    ASSERT_EQ(frames.size(), 2u);
    for (const Frame& f : frames) {
      EXPECT_EQ(f.depth_mm.size(), size);
      EXPECT_TRUE(f.colour.empty());
    }
  }
}

// Through OpenNI2's own API: a started stream keeps its mode (the frame thread sizes frames by
// it); stopped, it changes, and the frames come at the new size.
TEST(OpenNI2SimTest, VideoModeIsFixedWhileStarted) {
  OpenOpenNI2(Uri(), {});  // OpenNI2 initialised, as the source does it
  const std::string uri = Uri(",fps=29");
  openni::Device device;
  ASSERT_EQ(device.open(uri.c_str()), openni::STATUS_OK) << openni::OpenNI::getExtendedError();
  openni::VideoStream depth;
  ASSERT_EQ(depth.create(device, openni::SENSOR_DEPTH), openni::STATUS_OK);
  openni::VideoMode half = depth.getVideoMode();
  ASSERT_EQ(half.getResolutionX(), 640);
  half.setResolution(320, 240);
  ASSERT_EQ(depth.start(), openni::STATUS_OK);
  EXPECT_NE(depth.setVideoMode(half), openni::STATUS_OK);
  EXPECT_EQ(depth.getVideoMode().getResolutionX(), 640);
  depth.stop();
  EXPECT_EQ(depth.setVideoMode(half), openni::STATUS_OK);
  ASSERT_EQ(depth.start(), openni::STATUS_OK);
  openni::VideoStream* streams[] = {&depth};
  int ready = -1;
  ASSERT_EQ(openni::OpenNI::waitForAnyStream(streams, 1, &ready, 3000), openni::STATUS_OK);
  openni::VideoFrameRef frame;
  ASSERT_EQ(depth.readFrame(&frame), openni::STATUS_OK);
  EXPECT_EQ(frame.getWidth(), 320);
  EXPECT_EQ(frame.getHeight(), 240);
  frame.release();
  depth.stop();
  depth.destroy();
  device.close();
}

// The device's clock is exact (frame k at k/fps, to the microsecond OpenNI2 carries), and a
// tight Read loop keeps up with it: at 30 fps within [0.5, 1.2] x fps (loose bounds, for a
// loaded machine), and far above 30 when the device is faster (frames are dropped, as a real
// device's are, when the reader is slower).
TEST(OpenNI2SimTest, FrameRate) {
  for (const int fps : {30, 1000}) {
    SCOPED_TRACE("fps=" + std::to_string(fps));
    SourceOptions options;
    options.colour = false;
    options.fps = fps;
    auto source = OpenOpenNI2(Uri(",fps=" + std::to_string(fps)), options);
    Frame f;
    std::string message;
    ASSERT_EQ(source->Read(&f, &message), ReadStatus::kFrame) << message;
    const auto start = std::chrono::steady_clock::now();
    int reads = 0;
    while (std::chrono::steady_clock::now() - start < std::chrono::milliseconds(1000)) {
      ASSERT_EQ(source->Read(&f, &message), ReadStatus::kFrame) << message;
      ++reads;
      const auto expected_us = std::llround(f.source_index * 1e6 / fps);
      ASSERT_EQ(std::llround(f.timestamp_s * 1e6), expected_us) << "frame " << f.source_index;
    }
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double rate = reads / s;
    std::printf("fps=%d: %.1f frames/s read\n", fps, rate);
    RecordProperty("read_fps_at_" + std::to_string(fps), std::to_string(rate));
    if (fps == 30) {
      EXPECT_GE(rate, 0.5 * fps);
      EXPECT_LE(rate, 1.2 * fps);
    } else {
      EXPECT_GT(rate, 1.5 * 30);
    }
  }
}

TEST(OpenNI2SimTest, LiveRecipeEqualsTheDataset) {
  const std::string uri = std::string("floorbench-sim:recipe=") + kRecipe + ",scenes=" + kScenes +
                          ",max_frames=" + std::to_string(kFrames);
  SourceOptions options;
  options.timeout_s = 20;  // a frame renders in the device's frame thread
  const std::unique_ptr<DepthSource> source = OpenOpenNI2(uri, options);  // throws: fails
  const std::vector<Frame> frames = ReadFrames(*source, kFrames + 1);     // and round again
  ExpectDatasetFrames(frames, true);
}

}  // namespace
}  // namespace floorbench::hw

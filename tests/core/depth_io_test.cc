#include "core/depth_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

#include "tests/testing/option_error.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench {
namespace {

namespace fs = std::filesystem;

const CameraIntrinsics kK = KinectV1DepthIntrinsics();

class DepthIo : public test::TempDirTest {
 protected:
  std::string Imwrite(const std::string& name, const cv::Mat& image) const {
    EXPECT_TRUE(cv::imwrite(Path(name), image)) << name;
    return Path(name);
  }
  std::vector<std::string> Entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }
};

// Expects `f` to throw InputError whose message names `path`.
template <typename F>
void ExpectInputError(F f, const std::string& path) {
  try {
    f();
    ADD_FAILURE() << "no InputError for " << path;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

void ExpectReadDepthFails(const std::string& path) {
  ExpectInputError([&] { ReadDepth(path); }, path);
}

cv::Mat1w Millimetres() {
  cv::Mat1w mm(3, 4);
  mm << 0, 1, 500, 1000, 1234, 4500, 65535, 0, 2000, 3001, 7, 42;
  return mm;
}

TEST_F(DepthIo, PngMillimetresReadAsMetres) {
  const cv::Mat1w mm = Millimetres();
  const DepthImage depth = ReadDepth(Imwrite("mm.png", mm));
  ASSERT_EQ(depth.type(), CV_32FC1);
  ASSERT_EQ(depth.size(), mm.size());
  for (int r = 0; r < mm.rows; ++r) {
    for (int c = 0; c < mm.cols; ++c) {
      EXPECT_FLOAT_EQ(depth(r, c), mm(r, c) / 1000.0f) << r << "," << c;
    }
  }
  EXPECT_EQ(depth(0, 0), 0.f);
  EXPECT_EQ(depth(1, 3), 0.f);
  EXPECT_EQ(CountValid(depth), 10);
}

TEST_F(DepthIo, PngWithTumDepthScale) {
  const cv::Mat1w counts = Millimetres();
  const DepthImage depth = ReadDepth(Imwrite("tum.png", counts), DepthReadOptions{5000});
  for (int r = 0; r < counts.rows; ++r) {
    for (int c = 0; c < counts.cols; ++c) {
      EXPECT_FLOAT_EQ(depth(r, c), counts(r, c) / 5000.0f) << r << "," << c;
    }
  }
  EXPECT_THROW(DepthReadOptions{0}.Check(), OptionError);
  ExpectInputError([&] { ReadDepth(Path("tum.png"), DepthReadOptions{0}); }, "depth_scale");
  EXPECT_THROW(ReadDepth(Path("tum.png"), DepthReadOptions{-5}), InputError);
}

TEST_F(DepthIo, ExrInvalidValuesBecomeZero) {
  const float inf = std::numeric_limits<float>::infinity();
  cv::Mat1f metres(2, 4);
  metres << 1.25f, std::nanf(""), inf, -inf, -0.5f, 0.f, 3.75f, 0.001f;
  const DepthImage depth = ReadDepth(Imwrite("depth.exr", metres));
  ASSERT_EQ(depth.size(), metres.size());
  const float expected[] = {1.25f, 0.f, 0.f, 0.f, 0.f, 0.f, 3.75f, 0.001f};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(depth(i / 4, i % 4), expected[i]) << i;
}

TEST_F(DepthIo, UnreadableFilesThrowNamingTheFile) {
  ExpectReadDepthFails(Path("missing.png"));

  std::mt19937 rng(5);
  std::string noise(4096, '\0');
  for (char& ch : noise) ch = static_cast<char>(rng());
  ExpectReadDepthFails(WriteText("noise.png", noise));
  ExpectReadDepthFails(WriteText("noise.exr", noise));
  ExpectReadDepthFails(WriteText("empty.png", ""));

  // A real 16-bit PNG cut in half.
  cv::Mat1w big(120, 160);
  cv::randu(big, 0, 60000);
  const std::string whole = Imwrite("whole.png", big);
  const auto size = fs::file_size(whole);
  ASSERT_GT(size, 1000u);
  fs::copy_file(whole, Path("cut.png"));
  fs::resize_file(Path("cut.png"), size / 2);
  ExpectReadDepthFails(Path("cut.png"));
}

// A name longer than the file system allows (NAME_MAX is 255 here) cannot even be looked up:
// std::filesystem's throwing calls would throw filesystem_error; the readers say so in one line.
TEST_F(DepthIo, NamesTooLongForTheFileSystemAreInputErrors) {
  const std::string name = Path(std::string(300, 'd') + ".png");
  EXPECT_THROW(PathType(name), InputError);
  ExpectReadDepthFails(name);
  EXPECT_THROW(ReadLabels(name), InputError);
  EXPECT_THROW(ListDepthFrames(Path(std::string(300, 'f'))), InputError);
  EXPECT_EQ(PathType(Path("nothing_here.png")), fs::file_type::not_found);
  EXPECT_TRUE(IsFolder(dir_));
}

TEST_F(DepthIo, WrongImageKindsThrowNamingTheFile) {
  ExpectReadDepthFails(Imwrite("eight_bit.png", cv::Mat1b(4, 4, std::uint8_t{100})));
  ExpectReadDepthFails(Imwrite("rgb16.png", cv::Mat(4, 4, CV_16UC3, cv::Scalar(1000, 1000, 1000))));
  ExpectReadDepthFails(Imwrite("depth.jpg", cv::Mat1b(8, 8, std::uint8_t{100})));
  ExpectReadDepthFails(Imwrite("rgb.exr", cv::Mat(4, 4, CV_32FC3, cv::Scalar(1, 2, 3))));
  fs::create_directory(Path("folder.png"));
  ExpectReadDepthFails(Path("folder.png"));
}

TEST_F(DepthIo, CheckDepthSizeAgainstIntrinsics) {
  EXPECT_NO_THROW(CheckDepthSize(DepthImage(480, 640, 0.f), kK, "f.png"));
  ExpectInputError([] { CheckDepthSize(DepthImage(640, 480, 0.f), kK, "rotated.png"); },
                   "rotated.png");
  ExpectInputError([] { CheckDepthSize(DepthImage(240, 320, 0.f), kK, "half.png"); }, "half.png");
}

TEST_F(DepthIo, IntrinsicsRoundTripYamlAndJson) {
  CameraIntrinsics k;
  k.fx = 525.25;
  k.fy = 524.125;
  k.cx = 319.75;
  k.cy = 241.0625;
  k.width = 320;
  k.height = 240;
  for (const std::string name : {"camera.yaml", "camera.json"}) {
    WriteIntrinsics(k, Path(name));
    const CameraIntrinsics got = ReadIntrinsics(Path(name));
    EXPECT_DOUBLE_EQ(got.fx, k.fx) << name;
    EXPECT_DOUBLE_EQ(got.fy, k.fy) << name;
    EXPECT_DOUBLE_EQ(got.cx, k.cx) << name;
    EXPECT_DOUBLE_EQ(got.cy, k.cy) << name;
    EXPECT_EQ(got.width, 320) << name;
    EXPECT_EQ(got.height, 240) << name;
  }
}

TEST_F(DepthIo, IntrinsicsFromCameraMatrices) {
  // OpenCV's calibration output: an opencv-matrix and image_width / image_height.
  CameraIntrinsics k;
  for (const char* name : {"opencv.yaml", "opencv.xml"}) {
    {
      cv::FileStorage fs(Path(name), cv::FileStorage::WRITE);
      fs << "image_width" << 640 << "image_height" << 480;
      fs << "camera_matrix" << (cv::Mat1d(3, 3) << 575.5, 0, 315.25, 0, 576.25, 230.5, 0, 0, 1);
    }
    k = ReadIntrinsics(Path(name));
    EXPECT_DOUBLE_EQ(k.fx, 575.5) << name;
    EXPECT_DOUBLE_EQ(k.fy, 576.25) << name;
    EXPECT_DOUBLE_EQ(k.cx, 315.25) << name;
    EXPECT_DOUBLE_EQ(k.cy, 230.5) << name;
    EXPECT_EQ(k.width, 640) << name;
    EXPECT_EQ(k.height, 480) << name;
  }
  // ROS camera_info style {rows, cols, data}, no size: 0 x 0 means "the frames' size".
  k = ReadIntrinsics(WriteText("ros.yaml",
                               "%YAML:1.0\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
                               "  data: [525.0, 0.0, 319.5, 0.0, 526.0, 239.5, 0.0, 0.0, 1.0]\n"));
  EXPECT_DOUBLE_EQ(k.fx, 525.0);
  EXPECT_DOUBLE_EQ(k.fy, 526.0);
  EXPECT_DOUBLE_EQ(k.cy, 239.5);
  EXPECT_EQ(k.width, 0);
  EXPECT_EQ(k.height, 0);
  const std::string short_matrix = WriteText("short.yaml", "%YAML:1.0\nK:\n  data: [1.0, 2.0]\n");
  ExpectInputError([&] { ReadIntrinsics(short_matrix); }, short_matrix);
  const std::string half_size =
      WriteText("half.yaml", "%YAML:1.0\nfx: 1\nfy: 1\ncx: 1\ncy: 1\nwidth: 4\n");
  ExpectInputError([&] { ReadIntrinsics(half_size); }, half_size);
}

TEST(Intrinsics, ScaledIntrinsicsKeepThePixelGridsEdges) {
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  for (const double s : {0.25, 2.0, 3.0}) {
    const CameraIntrinsics f = ScaledIntrinsics(k, s);
    EXPECT_EQ(f.width, std::lround(640 * s));
    // A fine pixel centre f_u sits at coarse (f_u + 0.5) / s - 0.5; the image edges coincide.
    for (const double fu : {-0.5, 0.0, 7.0, f.width - 0.5}) {
      const double cu = (fu + 0.5) / s - 0.5;
      EXPECT_TRUE(f.Ray(fu, fu * 0.75).isApprox(k.Ray(cu, (fu * 0.75 + 0.5) / s - 0.5), 1e-12))
          << s << " " << fu;
    }
  }
}

TEST(Intrinsics, CheckNamesTheKey) {
  auto key_of_error = [](const CameraIntrinsics& k, bool require_size = true) {
    return test::OptionErrorKey([&] { k.Check(require_size); });
  };
  CameraIntrinsics k;
  EXPECT_EQ(key_of_error(k), "");
  k.fy = 0;
  EXPECT_EQ(key_of_error(k), "fy");
  k = {};
  k.cx = std::nan("");
  EXPECT_EQ(key_of_error(k), "cx");
  k = {};
  k.width = k.height = 0;
  EXPECT_EQ(key_of_error(k), "width");
  EXPECT_EQ(key_of_error(k, /*require_size=*/false), "");
  k.width = 640;
  EXPECT_EQ(key_of_error(k, /*require_size=*/false), "height");
}

TEST_F(DepthIo, BadIntrinsicsThrowNamingTheFile) {
  auto expect_bad = [](const std::string& path) {
    ExpectInputError([&] { ReadIntrinsics(path); }, path);
  };
  expect_bad(Path("missing.yaml"));
  expect_bad(WriteText("no_cy.json",
                       R"({"fx": 580, "fy": 580, "cx": 319.5, "width": 640, "height": 480})"));
  expect_bad(WriteText("zero_fx.json",
                       R"({"fx": 0, "fy": 580, "cx": 319.5, "cy": 239.5, "width": 640,
                           "height": 480})"));
  expect_bad(WriteText("negative_fy.yaml",
                       "%YAML:1.0\nfx: 580\nfy: -1\ncx: 319.5\ncy: 239.5\nwidth: 640\n"
                       "height: 480\n"));
  expect_bad(WriteText("text_fx.yaml",
                       "%YAML:1.0\nfx: abc\nfy: 580\ncx: 319.5\ncy: 239.5\nwidth: 640\n"
                       "height: 480\n"));
  expect_bad(WriteText("garbage.yaml", "{{{ [[ : : not yaml ]\n\x01\x02"));
  expect_bad(WriteText("garbage.json", "{\"fx\": [1, 2,,, }"));
}

TEST_F(DepthIo, ListDepthFramesSortsAndFilters) {
  for (const char* name : {"b.png", "a.exr", "c.PNG", "notes.txt", ".hidden.png", "d.png.bak"}) {
    WriteText(name, "x");
  }
  fs::create_directory(Path("sub.png"));
  const std::vector<std::string> frames = ListDepthFrames(dir_.string());
  EXPECT_EQ(frames, (std::vector<std::string>{Path("a.exr"), Path("b.png"), Path("c.PNG")}));
  EXPECT_TRUE(ListDepthFrames(Path("sub.png")).empty());
  ExpectInputError([&] { ListDepthFrames(Path("b.png")); }, Path("b.png"));
  ExpectInputError([&] { ListDepthFrames(Path("nowhere")); }, Path("nowhere"));
}

// As TUM's associate.py: closest pairs first, each frame once, within 20 ms.
TEST_F(DepthIo, AssociateTumFramesPairsNearestStampsOnce) {
  WriteText("depth.txt",
            "# depth maps\n1.000 depth/1.png\n1.033 depth/2.png\n1.066 depth/3.png\n"
            "2.000 depth/4.png\n");
  // 1.010 is nearest to 1.000 (10 ms); 1.040 to 1.033 (7 ms); 1.045 would also suit 1.033 but
  // that is taken, and it is 21 ms from 1.066, so 1.066 gets 1.070; 2.000 has nothing close.
  WriteText("rgb.txt", "1.045 rgb/c.png\n1.010 rgb/a.png\n1.040 rgb/b.png\n1.070 rgb/d.png\n");
  const std::vector<FramePair> pairs = AssociateTumFrames(dir_.string());
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0].depth.path, Path("depth/1.png"));
  EXPECT_EQ(pairs[0].rgb.path, Path("rgb/a.png"));
  EXPECT_EQ(pairs[1].rgb.path, Path("rgb/b.png"));
  EXPECT_EQ(pairs[2].depth.path, Path("depth/3.png"));
  EXPECT_EQ(pairs[2].rgb.path, Path("rgb/d.png"));
  EXPECT_DOUBLE_EQ(pairs[2].rgb.stamp_s, 1.070);
  EXPECT_EQ(AssociateTumFrames(dir_.string(), 0.001).size(), 0u);
  // The limit is strict at both ends: 20.000000000000018 ms before is too far, 19 ms after is not.
  WriteText("depth.txt", "1.000 d.png\n");
  WriteText("rgb.txt", "0.980 early.png\n");
  EXPECT_EQ(AssociateTumFrames(dir_.string()).size(), 0u);
  WriteText("rgb.txt", "1.019 late.png\n");
  EXPECT_EQ(AssociateTumFrames(dir_.string()).size(), 1u);
  WriteText("rgb.txt", "1.0\n");
  ExpectInputError([&] { AssociateTumFrames(dir_.string()); }, "rgb.txt");
  fs::remove(Path("rgb.txt"));
  ExpectInputError([&] { AssociateTumFrames(dir_.string()); }, "rgb.txt");
}

TEST_F(DepthIo, WriteImageAtomicLeavesOnlyTheTarget) {
  const cv::Mat1w image(6, 7, std::uint16_t{1234});
  WriteImageAtomic(image, Path("out.png"));
  EXPECT_EQ(Entries(), std::vector<std::string>{"out.png"});
  WriteImageAtomic(image * 2, Path("out.png"));  // overwrite
  EXPECT_EQ(Entries(), std::vector<std::string>{"out.png"});
  const cv::Mat read = cv::imread(Path("out.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(read.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(read, cv::Mat(image * 2), cv::NORM_INF), 0.0);

  const std::string nowhere = Path("no_such_folder/out.png");
  ExpectInputError([&] { WriteImageAtomic(image, nowhere); }, nowhere);
  ExpectInputError([&] { WriteImageAtomic(image, Path("out.unknownext")); },
                   Path("out.unknownext"));
  EXPECT_EQ(Entries(), std::vector<std::string>{"out.png"});
}

TEST_F(DepthIo, WriteTextAtomicLeavesOnlyTheTarget) {
  WriteTextAtomic("hello\n", Path("a.txt"));
  EXPECT_EQ(Entries(), std::vector<std::string>{"a.txt"});
  std::ifstream in(Path("a.txt"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "hello");
  ExpectInputError([&] { WriteTextAtomic("x", Path("missing/a.txt")); }, Path("missing/a.txt"));
}

// The one primitive under every atomic writer: a group appears whole or not at all.
TEST_F(DepthIo, WriteFilesAtomicRenamesOnlyWhenEveryOutputWasWritten) {
  std::vector<std::string> temps;
  WriteFilesAtomic({Path("a.txt"), Path("b.png")}, [&](std::size_t i, const std::string& temp) {
    temps.push_back(temp);
    std::ofstream(temp) << i;
    return true;
  });
  EXPECT_EQ(Entries(), (std::vector<std::string>{"a.txt", "b.png"}));
  ASSERT_EQ(temps.size(), 2u);
  EXPECT_EQ(fs::path(temps[0]).parent_path(), dir_);
  EXPECT_EQ(fs::path(temps[1]).extension(), ".png");  // writers pick formats by it
  EXPECT_TRUE(fs::path(temps[1]).filename().string().starts_with("."));

  // Refused, failed or throwing: nothing of the group is renamed, no temporary file stays.
  auto group = [&](const std::string& second, bool ok) {
    WriteFilesAtomic({Path("c.txt"), Path(second)}, [ok](std::size_t i, const std::string& temp) {
      std::ofstream(temp) << "new";
      return i == 0 || ok;
    });
  };
  ExpectInputError([&] { group("d.txt", false); }, Path("d.txt"));
  ExpectInputError([&] { group("nowhere/d.txt", true); }, "no such folder");
  fs::create_directory(Path("folder"));
  ExpectInputError([&] { group("folder", true); }, "is a folder");
  EXPECT_THROW(WriteFileAtomic(Path("c.txt"),
                               [](const std::string& temp) -> bool {
                                 std::ofstream(temp) << "half";
                                 throw InputError("c.txt: the writer gave up");
                               }),
               InputError);
  EXPECT_EQ(Entries(), (std::vector<std::string>{"a.txt", "b.png", "folder"}));
}

TEST_F(DepthIo, WriteTextsAtomicWritesTheBytesOfAGroupOrNone) {
  const std::string bytes("glTF\0\x01\xff", 7);  // binary, with a NUL
  WriteTextsAtomic({{"{}\n", Path("spec.json")}, {bytes, Path("scene.glb")}});
  EXPECT_EQ(Entries(), (std::vector<std::string>{"scene.glb", "spec.json"}));
  std::ifstream in(Path("scene.glb"), std::ios::binary);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()),
            bytes);
  const std::string nowhere = Path("nope/x.glb");
  ExpectInputError([&] { WriteTextsAtomic({{"{}", Path("b.json")}, {bytes, nowhere}}); }, nowhere);
  EXPECT_EQ(Entries(), (std::vector<std::string>{"scene.glb", "spec.json"}));
}

// Counts are std::round(depth * scale) where that lies in [1, 65535], else 0: checked on halves,
// the float just below a half, the range's ends, negatives, NaN and infinities, and a million
// random depths at the Kinect's and TUM's scales.
TEST(DepthToCounts, RoundsAsStdRoundWithinTheSixteenBitRange) {
  const auto expected = [](float z, double scale) {
    const double counts = std::round(z * scale);
    return (counts > 0 && counts <= 65535) ? static_cast<std::uint16_t>(counts) : std::uint16_t{0};
  };
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> values = {0.5f,     1.5f,     2.5f,  0.49999997f,   1.4999999f, 65534.5f,
                               65535.4f, 65535.5f, 1e30f, -0.5f,         -2.5f,      0.f,
                               -0.f,     inf,      -inf,  std::nanf(""), 1e-30f,     3.f};
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> metres(0.f, 70.f);
  for (int i = 0; i < 1000000; ++i) values.push_back(metres(rng));
  DepthImage depth(1, static_cast<int>(values.size()));
  std::copy(values.begin(), values.end(), depth.begin());
  for (const double scale : {1.0, 1000.0, 5000.0}) {
    const cv::Mat1w counts = DepthToCounts(depth, scale);
    int differ = 0;
    for (int i = 0; i < depth.cols; ++i) differ += counts(0, i) != expected(depth(0, i), scale);
    EXPECT_EQ(differ, 0) << scale;
  }
  EXPECT_EQ(DepthToCounts(depth, 1.0)(0, 0), 1);  // 0.5: away from zero
  EXPECT_EQ(DepthToCounts(depth, 1.0)(0, 2), 3);
  EXPECT_EQ(DepthToCounts(depth, 1.0)(0, 3), 0);
  EXPECT_EQ(DepthToCounts(depth, 1.0)(0, 7), 0);  // 65536 is past the range
}

TEST_F(DepthIo, WriteDepthPngRoundTrips) {
  DepthImage depth(48, 64);
  cv::randu(depth, 0.3, 12.0);
  depth(0, 0) = 0.f;
  depth(0, 1) = 70.f;     // beyond 65.535 m: no reading
  depth(0, 2) = -1.f;     // negative: no reading
  depth(0, 3) = 65.5f;    // still representable
  depth(0, 4) = 0.0004f;  // rounds to 0 mm: no reading
  depth(0, 5) = std::nanf("");
  WriteDepthPng(depth, Path("depth.png"));
  EXPECT_EQ(Entries(), std::vector<std::string>{"depth.png"});
  const DepthImage back = ReadDepth(Path("depth.png"));
  ASSERT_EQ(back.size(), depth.size());
  EXPECT_EQ(back(0, 0), 0.f);
  EXPECT_EQ(back(0, 1), 0.f);
  EXPECT_EQ(back(0, 2), 0.f);
  EXPECT_NEAR(back(0, 3), 65.5f, 5e-4);
  EXPECT_EQ(back(0, 4), 0.f);
  EXPECT_EQ(back(0, 5), 0.f);
  for (int r = 0; r < depth.rows; ++r) {
    for (int c = r == 0 ? 6 : 0; c < depth.cols; ++c) {
      ASSERT_NEAR(back(r, c), depth(r, c), 5e-4 + 1e-6) << r << "," << c;
    }
  }
  // TUM scale: 0.2 mm counts.
  WriteDepthPng(depth, Path("tum.png"), 5000);
  const DepthImage tum = ReadDepth(Path("tum.png"), DepthReadOptions{5000});
  EXPECT_NEAR(tum(10, 10), depth(10, 10), 1e-4 + 1e-6);
  EXPECT_EQ(tum(0, 3), 0.f);  // 65.5 m is beyond 65535 / 5000 m
}

}  // namespace
}  // namespace floorbench

namespace floorbench {
namespace {

// What the fuzzers found OpenCV 4.6's FileStorage crashing on is refused before it gets there.
TEST_F(DepthIo, StorageFilesThatCrashOpenCvAreRefusedInOneLine) {
  const auto write = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(Path(name), std::ios::binary) << bytes;
    return Path(name);
  };
  const std::string declaration = write("bad.xml", "<?xml versi=");
  const std::string nul = write("nul.yaml", std::string("fx: 1\0\0", 7));
  const std::string second = write("second.yaml", "<?xml n=\"10\"?><?xml v\t\t=\t\t");
  const std::string directive = write("hang.yaml", "%YAML:1.\".\n a:230\nb: 1\n");
  const std::string attribute = write("attribute.yaml", "<?xml n=\"10\"?><Ixml v\t\t=\t\t");
  const std::string bom = write("bom.yaml", "\xEF\xBB\xBF<?xml n=\"10\"?><Ixml v\t\t=\t\t");
  const std::string cr = write("cr.yaml", "<?xml n=" + std::string(100, '\r') + "\"\"?>");
  const std::string marker = write("marker.yaml", "%YAML:1.0\n--- x:0\nb: -1\n");
  const std::string ended = write("ended.yaml", "%YAML:1.0\na: 1\n...\n-\n");
  for (const std::string& path :
       {declaration, nul, second, directive, attribute, bom, cr, marker, ended}) {
    try {
      ReadIntrinsics(path);
      ADD_FAILURE() << path << " was read";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
  // Markup that is not well formed is refused with its line and what is wrong.
  const std::string head = "<?xml version=\"1.0\"?>\n<opencv_storage>\n";
  const std::pair<std::string, std::string> malformed[] = {
      {head + "<fx>570.</fy>\n</opencv_storage>\n", "line 3: </fy> closes no open tag"},
      {head + "<fx>570.</fx>\n", "line 4: <opencv_storage> is never closed"},
      {head + "<K type_id=opencv-matrix></K></opencv_storage>", "not in quotes"},
      {head + "<K type_id=\"opencv-matrix></K></opencv_storage>", "unclosed attribute value"},
      {head + "<K type_id></K></opencv_storage>", "line 3: an attribute without '='"},
      {head + "<1fx>1</1fx></opencv_storage>", "line 3: a malformed tag"},
      {head + "<!-- calibrated", "a comment that never ends"},
      {"<?xml version=\"1.0\"?><!DOCTYPE x><opencv_storage/>", "DOCTYPE and CDATA"},
      {head + "<fx", "the file ends inside a tag"},
      {head + "<note/></opencv_storage>", "an empty tag"},
  };
  for (const auto& [text, problem] : malformed) {
    const std::string path = write("malformed.xml", text);
    ExpectInputError([&] { ReadIntrinsics(path); }, path + ": not valid XML");
    ExpectInputError([&] { ReadIntrinsics(path); }, problem);
  }
  std::string deep = head;
  for (int i = 0; i < 65; ++i) deep += "<a>";
  ExpectInputError([&] { ReadIntrinsics(write("deep.xml", deep)); }, "nested more than 64 deep");
  // Well-formed markup still reads: comments, attributes, the CAPE calibration's form.
  const std::string good = write("good.xml",
                                 "<?xml version=\"1.0\"?>\n<!-- a comment -->\n"
                                 "<opencv_storage>\n<fx>570.</fx><fy>570.</fy><cx>319.5</cx>"
                                 "<cy>239.5</cy><width>640</width><height>480</height>\n"
                                 "<K type_id='opencv-matrix' ><rows>3</rows></K>\n"
                                 "</opencv_storage >\n");
  EXPECT_DOUBLE_EQ(ReadIntrinsics(good).fx, 570.0);
  ExpectInputError([&] { ReadIntrinsics(cr); }, "line 1 ends in a carriage return without");
  ExpectInputError([&] { ReadIntrinsics(marker); }, "line 2: content after the document marker");
  ExpectInputError([&] { ReadIntrinsics(ended); }, "line 4: content after the document end");
  // A megabyte of declaration or directive is refused, not matched by a recursive std::regex.
  std::string long_declaration = "<?xml";
  for (int i = 0; i < 200000; ++i) long_declaration += " a=\"\"";
  ExpectInputError([&] { ReadIntrinsics(write("long.xml", long_declaration + "?>\n<a></a>\n")); },
                   "a malformed <?xml ...?> declaration");
  ExpectInputError(
      [&] { ReadIntrinsics(write("long.yaml", "%YAML:1.0" + std::string(1 << 20, ' ') + "\n")); },
      "a malformed %YAML directive");
  // A document end followed by a new document, blank lines or comments is fine.
  const std::string documents = write("documents.yaml",
                                      "%YAML:1.0\n---\nfx: 572.\nfy: 570.\ncx: 319.5\ncy: 239.5\n"
                                      "...\n\n# the end\n");
  EXPECT_DOUBLE_EQ(ReadIntrinsics(documents).fx, 572.0);
  // Windows line ends are fine.
  std::string crlf =
      "<?xml version=\"1.0\"?>\r\n<opencv_storage>\r\n<fx>571.</fx><fy>570.</fy>"
      "<cx>319.5</cx><cy>239.5</cy>\r\n</opencv_storage>\r\n";
  EXPECT_DOUBLE_EQ(ReadIntrinsics(write("crlf.xml", crlf)).fx, 571.0);
  const std::string yaml = write("good.yaml",
                                 "%YAML:1.0\n---\nfx: 570.\nfy: 570.\ncx: 319.5\ncy: 239.5\n"
                                 "width: 640\nheight: 480\n");
  EXPECT_DOUBLE_EQ(ReadIntrinsics(yaml).cy, 239.5);
}

}  // namespace
}  // namespace floorbench

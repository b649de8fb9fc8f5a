// The image reader's checks before decoding: signature, header size bounds, formats.
#include "core/image_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "core/depth_io.h"
#include "core/types.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench {
namespace {

namespace fs = std::filesystem;

class ImageIoTest : public test::TempDirTest {
 protected:
  std::string Bytes(const std::string& name) const {
    std::ifstream in(Path(name), std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  std::string Error(const std::string& name) const {
    try {
      ReadImage(Path(name));
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

void Put32(std::string* b, std::size_t at, std::uint32_t v, bool big) {
  for (int i = 0; i < 4; ++i) (*b)[at + i] = char(v >> (big ? 24 - 8 * i : 8 * i));
}

TEST_F(ImageIoTest, ReadsWhatOpenCvWritesAtItsSize) {
  const cv::Mat1w depth(48, 64, std::uint16_t{1234});
  const cv::Mat1f metres(30, 40, 1.5f);
  const cv::Mat3b colour(20, 24, cv::Vec3b(1, 2, 3));
  ASSERT_TRUE(cv::imwrite(Path("d.png"), depth));
  ASSERT_TRUE(cv::imwrite(Path("c.jpg"), colour));
  ::setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0);
  ReadImage(Path("d.png"));  // enables EXR before the write below
  ASSERT_TRUE(cv::imwrite(Path("m.exr"), metres));
  EXPECT_EQ(cv::countNonZero(ReadImage(Path("d.png")) != depth), 0);
  EXPECT_EQ(ReadImage(Path("m.exr")).size(), metres.size());
  EXPECT_EQ(ReadColourImage(Path("c.jpg")).size(), colour.size());
  EXPECT_EQ(ReadColourImage(Path("d.png")).type(), CV_8UC3);
}

// A deterministic image of any type, every sample different from its neighbours.
cv::Mat Pattern(int rows, int cols, int type) {
  cv::Mat image(rows, cols, type);
  cv::RNG rng(7);
  rng.fill(image, cv::RNG::UNIFORM, 0, CV_MAT_DEPTH(type) == CV_32F ? 5.0 : 65536.0);
  return image;
}

double MaxDifference(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return -1;
  return cv::norm(a, b, cv::NORM_INF);
}

// Core's codecs (libpng, libjpeg, OpenEXR) against OpenCV's: the same pixels, both ways.
TEST_F(ImageIoTest, OurFilesAndOpenCvsAreTheSameImages) {
  for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3, CV_16UC4}) {
    SCOPED_TRACE(type);
    const cv::Mat image = Pattern(37, 53, type);
    ASSERT_TRUE(WriteImageFile(image, Path("ours.png")));
    EXPECT_EQ(MaxDifference(cv::imread(Path("ours.png"), cv::IMREAD_UNCHANGED), image), 0);
    ASSERT_TRUE(cv::imwrite(Path("theirs.png"), image));
    EXPECT_EQ(MaxDifference(ReadImage(Path("theirs.png")), image), 0);
    // At a zlib level both are libpng with the same settings: the same bytes.
    const std::vector<std::uint8_t> ours = EncodePng(image, 9);
    std::vector<std::uint8_t> theirs;
    ASSERT_TRUE(cv::imencode(".png", image, theirs, {cv::IMWRITE_PNG_COMPRESSION, 9}));
    EXPECT_EQ(ours, theirs);
  }
  for (const int type : {CV_32FC1, CV_32FC3}) {
    const cv::Mat image = Pattern(37, 53, type);
    ASSERT_TRUE(WriteImageFile(image, Path("ours.exr")));
    EXPECT_EQ(MaxDifference(cv::imread(Path("ours.exr"), cv::IMREAD_UNCHANGED), image), 0);
    ASSERT_TRUE(cv::imwrite(Path("theirs.exr"), image));
    EXPECT_EQ(MaxDifference(ReadImage(Path("theirs.exr")), image), 0);
  }
  for (const int type : {CV_8UC1, CV_8UC3}) {  // lossy: the same decoder must give the same pixels
    const cv::Mat image = Pattern(37, 53, type);
    ASSERT_TRUE(WriteImageFile(image, Path("ours.jpg")));
    const cv::Mat theirs = cv::imread(Path("ours.jpg"), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(MaxDifference(ReadImage(Path("ours.jpg")), theirs), 0);
    EXPECT_LT(cv::norm(theirs, image, cv::NORM_L1) / image.total() / image.channels(), 80);
  }
  // A 1-bit PNG expands to 0 and 255; colour reads expand grey, cut 16 bits to their high byte.
  const cv::Mat1b bilevel = Pattern(9, 17, CV_8UC1) > 127;
  ASSERT_TRUE(cv::imwrite(Path("bilevel.png"), bilevel, {cv::IMWRITE_PNG_BILEVEL, 1}));
  EXPECT_EQ(MaxDifference(ReadImage(Path("bilevel.png")), bilevel), 0);
  const cv::Mat deep = Pattern(9, 17, CV_16UC1);
  ASSERT_TRUE(WriteImageFile(deep, Path("deep.png")));
  EXPECT_EQ(MaxDifference(ReadColourImage(Path("deep.png")), cv::imread(Path("deep.png"))), 0);
  cv::Mat1b high(deep.size());
  for (int i = 0; i < deep.rows * deep.cols; ++i) high(i) = deep.at<std::uint16_t>(i) >> 8;
  std::vector<cv::Mat> bgr;
  cv::split(ReadColourImage(Path("deep.png")), bgr);
  for (const cv::Mat& channel : bgr) EXPECT_EQ(MaxDifference(channel, high), 0);
}

// The fast writer (libdeflate) read by OpenCV's decoder, an independent libpng: every type, sizes
// down to one pixel, a frame-sized noisy image, a view into a larger one (rows not contiguous),
// and runs long enough that the stream must be far smaller than the pixels.
TEST(FastPngWriter, OpenCvDecodesEveryTypeAndSizeToTheSamePixels) {
  for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3, CV_16UC4}) {
    for (const cv::Size size :
         {cv::Size(1, 1), cv::Size(1, 7), cv::Size(9, 1), cv::Size(640, 480)}) {
      SCOPED_TRACE(testing::Message() << type << " " << size);
      const cv::Mat image = Pattern(size.height, size.width, type);
      const std::vector<std::uint8_t> bytes = EncodePng(image);
      const cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
      EXPECT_EQ(MaxDifference(decoded, image), 0);
    }
  }
  const cv::Mat3w wide = Pattern(30, 50, CV_16UC3);
  const cv::Mat view = wide(cv::Rect(3, 4, 20, 11));
  EXPECT_EQ(MaxDifference(cv::imdecode(EncodePng(view), cv::IMREAD_UNCHANGED), view), 0);
  cv::Mat1w ramp(480, 640);
  for (int v = 0; v < ramp.rows; ++v)
    for (int u = 0; u < ramp.cols; ++u) ramp(v, u) = static_cast<std::uint16_t>(1000 + v);
  const std::vector<std::uint8_t> small = EncodePng(ramp);
  EXPECT_EQ(MaxDifference(cv::imdecode(small, cv::IMREAD_UNCHANGED), ramp), 0);
  EXPECT_LT(small.size(), ramp.total() * 2 / 50);  // the Sub filter makes each row one run
}

// The EXR writer (OpenEXR's Core API, ZIP chunks by libdeflate) read back by OpenEXR's C++ reader,
// ours and OpenCV's: 1, 3 and 4 channels; one pixel, a last chunk of fewer than 16 lines, a
// smooth frame (chunks compressed) and random bits (chunks stored as they are); bit for bit.
TEST_F(ImageIoTest, ExrWriterRoundTripsEveryChannelCountAndSizeBitForBit) {
  ::setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0);
  cv::RNG rng(3);
  for (const int channels : {1, 3, 4}) {
    for (const cv::Size size : {cv::Size(1, 1), cv::Size(53, 37), cv::Size(640, 480)}) {
      SCOPED_TRACE(testing::Message() << channels << " " << size);
      cv::Mat smooth(size, CV_32FC(channels)), bits(size, CV_32FC(channels));
      for (int v = 0; v < size.height; ++v) {
        for (int x = 0; x < size.width * channels; ++x) {
          smooth.ptr<float>(v)[x] = 0.5f + 0.01f * v + 1e-4f * x;
          // Random finite floats: exponent and mantissa bits alike leave deflate nothing.
          bits.ptr<float>(v)[x] =
              std::ldexp(static_cast<float>(rng.uniform(0.5, 1.0)), rng.uniform(-60, 60));
        }
      }
      for (const cv::Mat& image : {smooth, bits}) {
        ASSERT_TRUE(WriteImageFile(image, Path("w.exr")));
        const cv::Mat ours = ReadImage(Path("w.exr"));
        ASSERT_EQ(ours.size(), image.size());
        ASSERT_EQ(ours.type(), image.type());
        EXPECT_EQ(cv::norm(ours, image, cv::NORM_INF), 0);
        if (channels != 4) {  // OpenCV reads B, G, R or Y
          EXPECT_EQ(MaxDifference(cv::imread(Path("w.exr"), cv::IMREAD_UNCHANGED), image), 0);
        }
      }
    }
  }
  // Frame-sized: the smooth frame compresses to a fraction, the random one does not.
  cv::Mat1f smooth(480, 640), bits(480, 640);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      smooth(v, u) = 1.f + 0.001f * v;
      bits(v, u) = std::ldexp(static_cast<float>(rng.uniform(0.5, 1.0)), rng.uniform(-60, 60));
    }
  }
  ASSERT_TRUE(WriteImageFile(smooth, Path("smooth.exr")));
  ASSERT_TRUE(WriteImageFile(bits, Path("bits.exr")));
  EXPECT_LT(Bytes("smooth.exr").size(), 640 * 480 * 4 / 20);
  EXPECT_GT(Bytes("bits.exr").size(), 640 * 480 * 4);  // stored, plus header and offsets
}

TEST_F(ImageIoTest, WritingATypeTheFormatCannotHoldIsAnInputErrorAndWritesNothing) {
  const std::string exr = Path("labels.exr"), jpg = Path("depth.jpg"), bmp = Path("frame.bmp");
  EXPECT_THROW(WriteImageAtomic(cv::Mat1b(4, 4, 1), exr), InputError);
  EXPECT_EQ(*ImageWriteProblem(cv::Mat1b(4, 4, 1), exr),
            "EXR holds 32-bit float images of 1, 3 or 4 channels");
  EXPECT_EQ(*ImageWriteProblem(cv::Mat1w(4, 4, 1), jpg),
            "JPEG holds 8-bit images of 1 or 3 channels");
  EXPECT_EQ(*ImageWriteProblem(cv::Mat1b(4, 4, 1), bmp), "not a .png, .jpg or .exr file name");
  EXPECT_FALSE(ImageWriteProblem(cv::Mat1f(4, 4, 1.0f), Path("d.EXR")));
  EXPECT_THROW(WriteImageFile(cv::Mat1b(4, 4, 1), exr), std::invalid_argument);
  EXPECT_FALSE(fs::exists(exr));
}

TEST_F(ImageIoTest, RefusesHeadersAskingForTooManyPixelsBeforeDecoding) {
  ASSERT_TRUE(cv::imwrite(Path("d.png"), cv::Mat1w(48, 64, std::uint16_t{1})));
  std::string png = Bytes("d.png");
  Put32(&png, 16, 100000, true);  // width; IHDR's CRC is left wrong: the size check comes first
  WriteText("wide.png", png);
  EXPECT_NE(Error("wide.png").find("wide.png: 100000x48 pixels is beyond the limit of 16384"),
            std::string::npos);
  Put32(&png, 16, 10000, true), Put32(&png, 20, 10000, true);  // each side fits, the area not
  WriteText("big.png", png);
  EXPECT_NE(Error("big.png").find("10000x10000 pixels is beyond"), std::string::npos);

  ::setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0);
  ReadImage(Path("d.png"));
  ASSERT_TRUE(cv::imwrite(Path("m.exr"), cv::Mat1f(30, 40, 1.0f)));
  std::string exr = Bytes("m.exr");
  const std::size_t window = exr.find(std::string("dataWindow\0box2i\0", 17));
  ASSERT_NE(window, std::string::npos);
  Put32(&exr, window + 17 + 4 + 12, 1 << 20, false);  // yMax
  WriteText("tall.exr", exr);
  EXPECT_NE(Error("tall.exr").find("40x1048577 pixels is beyond"), std::string::npos);

  ASSERT_TRUE(cv::imwrite(Path("c.jpg"), cv::Mat3b(20, 24, cv::Vec3b(1, 2, 3))));
  std::string jpg = Bytes("c.jpg");
  const std::size_t sof = jpg.find("\xFF\xC0");
  ASSERT_NE(sof, std::string::npos);
  jpg[sof + 5] = char(0xFF), jpg[sof + 6] = char(0xFF);  // height 65535
  WriteText("tall.jpg", jpg);
  EXPECT_NE(Error("tall.jpg").find("24x65535 pixels is beyond"), std::string::npos);
}

// OpenEXR allocates an attribute's claimed size before reading it: a 1 kB file could ask for GBs.
TEST_F(ImageIoTest, RefusesExrAttributesLargerThanTheFileBeforeDecoding) {
  ASSERT_TRUE(cv::imwrite(Path("d.png"), cv::Mat1w(4, 4, std::uint16_t{1})));
  ::setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0);
  ReadImage(Path("d.png"));
  ASSERT_TRUE(cv::imwrite(Path("m.exr"), cv::Mat1f(30, 40, 1.0f)));
  const std::string exr = Bytes("m.exr");
  const std::string kLineOrder("lineOrder\0lineOrder\0", 20);
  const std::size_t line_order = exr.find(kLineOrder);
  ASSERT_NE(line_order, std::string::npos);
  ASSERT_GT(line_order, exr.find("dataWindow"));  // after the size: the walk must not stop there
  std::string huge = exr;
  Put32(&huge, line_order + kLineOrder.size(), 1u << 30, false);
  WriteText("huge.exr", huge);
  EXPECT_NE(Error("huge.exr")
                .find("huge.exr: corrupt OpenEXR header (attribute 'lineOrder' "
                      "claims 1073741824 bytes, past the end of the " +
                      std::to_string(exr.size()) + "-byte file)"),
            std::string::npos)
      << Error("huge.exr");
  std::string negative = exr;
  Put32(&negative, line_order + kLineOrder.size(), 0xFFFFFFFFu, false);
  WriteText("negative.exr", negative);
  EXPECT_NE(Error("negative.exr").find("claims -1 bytes"), std::string::npos);
  EXPECT_EQ(ReadImage(Path("m.exr")).size(), cv::Size(40, 30));  // the unchanged file still reads

  // A channel sampled every -1 pixels made OpenEXR size a line buffer at 1.6 GB; a dataWindow of
  // another type was ignored for a default one.
  const std::string kY("Y\0", 2);
  const std::size_t y = exr.find(kY, exr.find("chlist"));
  ASSERT_NE(y, std::string::npos);
  std::string sampled = exr;
  Put32(&sampled, y + kY.size() + 8, 0xFFFFFFFFu, false);  // xSampling
  WriteText("sampled.exr", sampled);
  EXPECT_NE(
      Error("sampled.exr").find("unsupported OpenEXR channel 'Y' (pixel type 2, sampling -1x1"),
      std::string::npos)
      << Error("sampled.exr");
  std::string retyped = exr;
  retyped.replace(retyped.find("box2i"), 5, "bo|2i");
  WriteText("retyped.exr", retyped);
  EXPECT_NE(Error("retyped.exr").find("attribute 'dataWindow' is of type 'bo|2i', not box2i"),
            std::string::npos)
      << Error("retyped.exr");
}

TEST_F(ImageIoTest, RefusesWrongSignaturesFormatsAndMissingFiles) {
  WriteText("dicom.png", std::string(128, '\0') + "DICM");
  EXPECT_NE(Error("dicom.png").find("dicom.png: not a PNG file"), std::string::npos);
  WriteText("text.jpg", "hello");
  EXPECT_NE(Error("text.jpg").find("not a JPEG file"), std::string::npos);
  WriteText("short.exr", "\x76\x2f\x31\x01");
  EXPECT_NE(Error("short.exr").find("short.exr: corrupt OpenEXR header"), std::string::npos);
  WriteText("frame.bmp", "BM");
  EXPECT_NE(Error("frame.bmp").find("unsupported image format"), std::string::npos);
  EXPECT_NE(Error("none.png").find("none.png: file not found"), std::string::npos);
  fs::create_directories(Path("folder.png"));
  EXPECT_NE(Error("folder.png").find("not a regular file"), std::string::npos);
  ASSERT_TRUE(cv::imwrite(Path("d.png"), cv::Mat1w(48, 64, std::uint16_t{1})));
  // Cut inside a chunk: refused before decoding, as stb_image reserves what a chunk claims.
  const std::string png = Bytes("d.png");
  WriteText("cut.png", png.substr(0, 60));
  EXPECT_NE(Error("cut.png").find("cut.png: corrupt PNG (chunk 'IDAT' claims"), std::string::npos)
      << Error("cut.png");
  // Whole chunks but corrupt data: the decoder's refusal.
  std::string scrambled = png;
  const std::size_t idat = png.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  for (std::size_t i = idat + 6; i < idat + 16; ++i) scrambled[i] = char(0xA5);
  WriteText("scrambled.png", scrambled);
  EXPECT_NE(Error("scrambled.png").find("scrambled.png: cannot be decoded as an image"),
            std::string::npos)
      << Error("scrambled.png");
  const std::vector<std::uint8_t> bytes(png.begin(), png.end());
  EXPECT_EQ(ImageFormatOfBytes(bytes.data(), bytes.size()), ImageFormat::kPng);
  EXPECT_NO_THROW(CheckImageBytes(bytes.data(), bytes.size(), ImageFormat::kPng, "texture"));
  try {
    CheckImageBytes(bytes.data(), 60, ImageFormat::kPng, "texture 3");
    ADD_FAILURE() << "a cut PNG in memory passed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("texture 3: corrupt PNG (chunk 'IDAT' claims"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace floorbench

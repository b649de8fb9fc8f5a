// The image reader's checks before decoding: signature, header size bounds, formats.
#include "core/image_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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
  WriteText("cut.png", Bytes("d.png").substr(0, 60));
  EXPECT_NE(Error("cut.png").find("cut.png: cannot be decoded as an image"), std::string::npos);
}

}  // namespace
}  // namespace floorbench

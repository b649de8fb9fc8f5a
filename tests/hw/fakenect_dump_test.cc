// The checks that keep fakenect from exiting, reading past a frame or sleeping for hours.
#include "hw/fakenect_dump.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/types.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench::hw {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kDepthBytes = 640 * 480 * 2, kRgbBytes = 640 * 480 * 3;

class FakenectDumpTest : public test::TempDirTest {
 protected:
  void Frame(const std::string& name, const std::string& header, std::size_t bytes) {
    WriteText(name, header + std::string(bytes, '\x01'));
  }
  // The message of the InputError the dump gives.
  std::string Error() {
    try {
      CheckFakenectDump(dir_.string());
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(FakenectDumpTest, CountsTheRecordsOfAWellFormedDump) {
  WriteText("INDEX.txt",
            "a-1.000000-0.dump\nr-1.010000-100.ppm\nd-1.020000-200.pgm\nd-4.520000-300.pgm\n\n"
            "d-9.0-400.pgm\n");  // fakenect stops at the empty line: the last record is never read
  WriteText("a-1.000000-0.dump", "tilt");
  Frame("r-1.010000-100.ppm", "P6 640 480 255\n", kRgbBytes);
  Frame("d-1.020000-200.pgm", "P5 640 480 65535\n", kDepthBytes);
  Frame("d-4.520000-300.pgm", "P5 640 480 65535\n", kDepthBytes + 7);
  const FakenectDumpSummary s = CheckFakenectDump(dir_.string());
  EXPECT_EQ(s.records, 4);
  EXPECT_EQ(s.depth_frames, 2);
  EXPECT_EQ(s.rgb_frames, 1);
  EXPECT_DOUBLE_EQ(s.seconds, 3.52);
}

TEST_F(FakenectDumpTest, RefusesWhatFakenectWouldCrashOrHangOn) {
  EXPECT_NE(Error().find("INDEX.txt: not found"), std::string::npos);
  WriteText("INDEX.txt", "d-1.0-0.pgm\n");
  EXPECT_NE(Error().find("line 1: lists d-1.0-0.pgm, which is missing"), std::string::npos);
  Frame("d-1.0-0.pgm", "P5 640 480 65535\n", kDepthBytes - 1);  // one byte short: read past
  EXPECT_NE(Error().find("holds 614399 bytes after its header, a 640x480 frame needs 614400"),
            std::string::npos);
  WriteText("d-1.0-0.pgm", std::string(kDepthBytes + 20, '\x01'));  // no header line: exit(1)
  EXPECT_NE(Error().find("d-1.0-0.pgm: no PGM/PPM header line"), std::string::npos);
  WriteText("d-1.0-0.pgm", std::string("P5\0 640\n", 8) +
                               std::string(kDepthBytes, '\x01'));  // strchr stops at NUL
  EXPECT_NE(Error().find("no PGM/PPM header line"), std::string::npos);
  Frame("d-1.0-0.pgm", "P5 640 480 65535\n", kDepthBytes);
  Frame("d-12.5-1.pgm", "P5 640 480 65535\n", kDepthBytes);
  WriteText("INDEX.txt", "d-1.0-0.pgm\nd-12.5-1.pgm\n");  // fakenect would sleep 11.5 s
  EXPECT_NE(Error().find("line 2: walltime 12.5 is more than 10 s from the previous"),
            std::string::npos);
  WriteText("INDEX.txt", "x-1.0-0.pgm\n");
  EXPECT_NE(Error().find("line 1: not a fakenect record name"), std::string::npos);
  WriteText("INDEX.txt", "d-1.0-0.pgm\r\n");  // a Windows line end is part of the name
  EXPECT_NE(Error().find("not a fakenect record name"), std::string::npos);
  WriteText("INDEX.txt", "d-1.0-9999999999.pgm\n");
  EXPECT_NE(Error().find("timestamp beyond 32 bits"), std::string::npos);
  fs::create_directories(dir_ / "sub");
  WriteText("INDEX.txt", "d-1.0-0.pgm\nd-1.0-0-../../x\n");
  EXPECT_NE(Error().find("line 2: not a fakenect record name"), std::string::npos);
}

}  // namespace
}  // namespace floorbench::hw

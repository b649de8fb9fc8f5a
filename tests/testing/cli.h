// Running the built floorbench binary from tests, as a user would.
#pragma once

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/testing/temp_dir_test.h"

namespace floorbench::test {

struct Outcome {
  int code = -1;
  std::string out, err;
};

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs `binary args`, its stdout and stderr captured in files under `capture_dir`.
inline Outcome RunCommand(const std::string& binary, const std::string& args,
                          const std::string& capture_dir) {
  const std::string out = capture_dir + "/stdout.txt", err = capture_dir + "/stderr.txt";
  const int status = std::system((binary + " " + args + " >" + out + " 2>" + err).c_str());
  Outcome run;
  run.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = Slurp(out);
  run.err = Slurp(err);
  return run;
}

#ifdef FLOORBENCH_BIN
// A fresh folder per test and the built binary (FLOORBENCH_BIN) to run in it.
class CliTestBase : public TempDirTest {
 protected:
  Outcome Floorbench(const std::string& args) const {
    return RunCommand(FLOORBENCH_BIN, args, dir_.string());
  }
  // Exit code 2 and one error line that mentions `what`.
  static void ExpectBadInput(const Outcome& run, const std::string& what) {
    EXPECT_EQ(run.code, 2) << run.err;
    EXPECT_NE(run.err.find(what), std::string::npos) << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  }
};
#endif

}  // namespace floorbench::test

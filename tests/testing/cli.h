// Running the built floorbench binary from tests, as a user would.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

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

}  // namespace floorbench::test

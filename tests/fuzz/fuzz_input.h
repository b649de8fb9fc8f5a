// What every harness shares: the fuzzer's bytes as files in a folder of their own (the readers
// take paths, as the CLI gives them), and the rule they all check: bad input is an InputError,
// one line, and nothing else escapes (another exception would reach the user as something other
// than one clear line, "internal error", exit 3).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/types.h"

namespace floorbench::fuzz {

// This process's folder PREFIX_PID under the temporary folder, emptied when made and removed with
// what it holds when destroyed; kept in a function-local static, it lives as long as the process.
// (An atexit handler registered while such a static was built ran after it was destroyed: a
// use-after-free at exit, which CI's fuzz step caught.)
class ProcessFolder {
 public:
  explicit ProcessFolder(const std::string& prefix);
  ~ProcessFolder();
  ProcessFolder(const ProcessFolder&) = delete;
  ProcessFolder& operator=(const ProcessFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// A fresh, empty folder for one input (the same path every call in a process), removed at exit.
std::string FreshFolder();

// The input as one file NAME in FreshFolder(); returns its path.
std::string WriteInput(const std::uint8_t* data, std::size_t size, const std::string& name);

// Several files in one input, for the readers that take folders (a .gltf and its buffers, a TUM
// folder, a recording, a fakenect dump): parts separated by kPartMarker, each
//   "\n%%FILE NAME[ SIZE]\n" CONTENT
// with the bytes before the first marker (if any) the file `first_name`. NAME may hold one '/'
// (depth/x.png) and no "..": others are skipped. A SIZE (at most kMaxPartSize) pads or cuts CONTENT
// to SIZE bytes, so that a 600 kB Kinect frame costs the fuzzer a few bytes. Returns the folder.
inline constexpr char kPartMarker[] = "\n%%FILE ";
inline constexpr std::size_t kMaxPartSize = std::size_t{4} << 20;
std::string WriteFolder(const std::uint8_t* data, std::size_t size, const std::string& first_name);

// The inverse, for seeds: files (name, bytes) as one input; a name may end in " SIZE".
std::string Pack(const std::vector<std::pair<std::string, std::string>>& files);
// The bytes of a file of the repository (FLOORBENCH_SOURCE_DIR/relative) or of any path.
std::string RepoFile(const std::string& relative);
std::string FileBytes(const std::string& path);
// Every file under `folder` as (relative name, bytes), sorted by name: a folder as seed parts.
std::vector<std::pair<std::string, std::string>> FolderFiles(const std::string& folder);

// Runs `read`: true when it succeeds, false when it throws a one-line InputError. Aborts (the
// fuzzer's crash) on an empty or multi-line InputError and on any other exception.
template <typename F>
bool ReadsOrRefuses(F&& read);
[[noreturn]] void Abort(const char* what, const std::string& message);
// The message of the last refusal, for tests that say why a seed was refused.
std::string& LastRefusal();

template <typename F>
bool ReadsOrRefuses(F&& read) {
  try {
    read();
    return true;
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.empty() || what.find('\n') != std::string::npos)
      Abort("InputError not one line", what);
    LastRefusal() = what;
  } catch (const std::exception& e) {
    Abort("not an InputError", e.what());
  }
  return false;
}

}  // namespace floorbench::fuzz

#include "tools/floorbench/opencv_gui.h"

#include <dlfcn.h>

#include <filesystem>
#include <mutex>

#include "core/depth_io.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;

constexpr char kPluginName[] = "libfloorbench_opencv_gui.so";

// Beside the running binary first (build/bin and build/tests both sit beside build/lib), then
// where this build put it.
std::string PluginPath() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = exe.parent_path().parent_path() / "lib/floorbench" / kPluginName;
    if (fs::is_regular_file(beside, ec)) return beside.string();
  }
  return std::string(FLOORBENCH_PLUGIN_DIR) + "/" + kPluginName;
}

const OpenCvGuiPlugin* Load() {
  const std::string path = PluginPath();
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = ::dlerror();
    throw InputError(path + ": cannot load OpenCV's video and window plugin (" +
                     (why != nullptr ? why : "unknown reason") + ")");
  }
  using Entry = const OpenCvGuiPlugin* (*)();
  const auto entry = reinterpret_cast<Entry>(::dlsym(handle, "FloorbenchOpenCvGui"));
  if (entry == nullptr) throw InputError(path + ": no FloorbenchOpenCvGui in the plugin");
  return entry();
}

}  // namespace

const OpenCvGuiPlugin& OpenCvGui() {
  static std::once_flag once;
  static const OpenCvGuiPlugin* plugin = nullptr;
  std::call_once(once, [] { plugin = Load(); });
  return *plugin;
}

}  // namespace floorbench::cli

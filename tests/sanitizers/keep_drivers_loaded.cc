// LD_PRELOADed into the ASan tests that load OpenNI2's drivers (floorbench_keep_drivers_loaded
// in cmake/FloorbenchHelpers.cmake). OpenNI2 unloads its drivers at shutdown, before
// LeakSanitizer reports, and what they never freed is then left without a stack to name. Opened
// here first with RTLD_NODELETE, they stay mapped to the end: the system drivers' leaks are
// suppressed by module (lsan.supp), the simulated device's are reported.
#include <dirent.h>
#include <dlfcn.h>

#include <cstdlib>
#include <string>

namespace {

__attribute__((constructor)) void KeepDriversLoaded() {
  const char* dir = std::getenv("FLOORBENCH_KEEP_LOADED");
  // Only in the sanitized test itself, not the shell or unshare that start it.
  if (dir == nullptr || ::dlsym(RTLD_DEFAULT, "__asan_init") == nullptr) return;
  DIR* folder = ::opendir(dir);
  if (folder == nullptr) return;
  while (const dirent* entry = ::readdir(folder)) {
    const std::string name = entry->d_name;
    if (name.rfind("lib", 0) != 0 || name.find(".so") == std::string::npos) continue;
    ::dlopen((std::string(dir) + "/" + name).c_str(), RTLD_NOW | RTLD_NODELETE);
  }
  ::closedir(folder);
}

}  // namespace

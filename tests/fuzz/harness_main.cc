// The harnesses of harnesses.h as one libFuzzer binary: run as fuzz_NAME (a link to it), it fuzzes
// harness NAME. With FLOORBENCH_FUZZ_SEEDS=DIR it writes that harness's seed corpus into DIR and
// exits instead (tools/sanitize.sh starts every run from it).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/fuzz/harnesses.h"

namespace {

const floorbench::fuzz::Harness* harness = nullptr;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  const std::string program = std::filesystem::path((*argv)[0]).filename().string();
  const std::string name = program.rfind("fuzz_", 0) == 0 ? program.substr(5) : program;
  harness = floorbench::fuzz::FindHarness(name);
  if (harness == nullptr) {
    std::fprintf(stderr,
                 "%s: no harness %s; run it as fuzz_NAME with NAME one of:", program.c_str(),
                 name.c_str());
    for (const auto& h : floorbench::fuzz::Harnesses()) std::fprintf(stderr, " %s", h.name);
    std::fprintf(stderr, "\n");
    std::exit(2);
  }
  if (const char* dir = std::getenv("FLOORBENCH_FUZZ_SEEDS")) {
    std::filesystem::create_directories(dir);
    int i = 0;
    for (const std::string& seed : harness->seeds()) {
      std::ofstream(std::string(dir) + "/seed_" + std::to_string(i++), std::ios::binary)
          .write(seed.data(), static_cast<std::streamsize>(seed.size()));
    }
    std::printf("%s: %d seeds in %s\n", harness->name, i, dir);
    std::exit(0);
  }
  (void)argc;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  harness->run(data, size);
  return 0;
}

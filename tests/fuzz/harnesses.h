// The libFuzzer harnesses, one per reader the CLI uses, each as a function of the fuzzer's bytes
// calling the reader's own entry point, with seeds built from the repository's files or written
// by floorbench itself. tests/fuzz/harness_main.cc makes each a fuzzer (fuzz_NAME); the test
// suite (fuzz/harnesses) replays every seed and every regression input through the same code.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace floorbench::fuzz {

struct Harness {
  const char* name;
  // True when the input was read, false when it was refused in one InputError line; aborts on
  // anything else (tests/fuzz/fuzz_input.h).
  bool (*run)(const std::uint8_t* data, std::size_t size);
  // Inputs the reader accepts: the corpus a run starts from.
  std::vector<std::string> (*seeds)();
};

// Every harness, by name. The CMake list of fuzzers is read from harnesses.cc's table.
const std::vector<Harness>& Harnesses();
const Harness* FindHarness(const std::string& name);  // nullptr when there is none

inline bool RunOn(const Harness& h, const std::string& input) {
  return h.run(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
}

}  // namespace floorbench::fuzz

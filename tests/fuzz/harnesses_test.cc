// The harnesses as the test suite runs them: every seed must be read (a harness whose seeds are
// refused would fuzz only its reader's first check), every input a fuzzer found a crash or hang
// with (regressions/HARNESS/) must now be read or refused in one line, and the folder format the
// multi-file harnesses share must keep inputs inside their folder.
#include "tests/fuzz/harnesses.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include "tests/fuzz/fuzz_input.h"

namespace floorbench::fuzz {
namespace {

namespace fs = std::filesystem;

TEST(FuzzHarnesses, EverySeedIsRead) {
  ASSERT_GE(Harnesses().size(), 18u);
  std::set<std::string> names;
  for (const Harness& h : Harnesses()) {
    EXPECT_TRUE(names.insert(h.name).second) << h.name << " twice";
    const std::vector<std::string> seeds = h.seeds();
    EXPECT_FALSE(seeds.empty()) << h.name;
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      EXPECT_TRUE(RunOn(h, seeds[i]))
          << h.name << " refuses its seed " << i << ": " << LastRefusal();
    }
  }
}

TEST(FuzzHarnesses, EveryKeptInputIsReadOrRefusedInOneLine) {
  const fs::path root = fs::path(FLOORBENCH_SOURCE_DIR) / "tests" / "fuzz" / "regressions";
  int replayed = 0;
  for (const fs::directory_entry& folder : fs::directory_iterator(root)) {
    const Harness* h = FindHarness(folder.path().filename().string());
    ASSERT_NE(h, nullptr) << folder.path() << ": no such harness";
    for (const fs::directory_entry& file : fs::directory_iterator(folder.path())) {
      SCOPED_TRACE(file.path().string());
      RunOn(*h, FileBytes(file.path().string()));  // aborts on a crash, as the fuzzer would
      ++replayed;
    }
  }
  EXPECT_GE(replayed, 3);
}

std::string Contents(const fs::path& path) { return FileBytes(path.string()); }

TEST(FuzzInput, FolderPartsAreWrittenSizedAndKeptInside) {
  const std::string input = Pack({{"", "main"},
                                  {"depth/a.png", "xy"},
                                  {"big.bin 5", "abcdefgh"},
                                  {"pad.bin 4", "a"},
                                  {"../escape.txt", "no"},
                                  {"/abs.txt", "no"},
                                  {"a/b/c.txt", "no"}});
  const fs::path folder =
      WriteFolder(reinterpret_cast<const std::uint8_t*>(input.data()), input.size(), "first.txt");
  EXPECT_EQ(Contents(folder / "first.txt"), "main");
  EXPECT_EQ(Contents(folder / "depth/a.png"), "xy");
  EXPECT_EQ(Contents(folder / "big.bin"), "abcde");
  EXPECT_EQ(Contents(folder / "pad.bin"), std::string("a\0\0\0", 4));
  EXPECT_FALSE(fs::exists(folder.parent_path() / "escape.txt"));
  EXPECT_FALSE(fs::exists("/abs.txt"));
  EXPECT_FALSE(fs::exists(folder / "a"));
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(folder)) files += e.is_regular_file();
  EXPECT_EQ(files, 4);
  // Each input starts from an empty folder.
  const std::string next = "only";
  WriteFolder(reinterpret_cast<const std::uint8_t*>(next.data()), next.size(), "first.txt");
  EXPECT_FALSE(fs::exists(folder / "big.bin"));
  EXPECT_EQ(Contents(folder / "first.txt"), "only");
}

}  // namespace
}  // namespace floorbench::fuzz

#include "hw/fakenect_dump.h"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <regex>

#include "core/types.h"

namespace floorbench::hw {
namespace {

namespace fs = std::filesystem;

constexpr std::uintmax_t kDepthBytes = 640 * 480 * 2, kRgbBytes = 640 * 480 * 3;
// A PGM/PPM header line ("P5 640 480 65535") is short; fakenect finds its end with strchr.
constexpr std::size_t kMaxHeader = 256;

// fakenect skips the header with strchr(data, '\n'): a NUL first, or no newline, exits it.
void CheckFrameFile(const fs::path& file, std::uintmax_t frame_bytes) {
  std::ifstream in(file, std::ios::binary);
  std::string head(kMaxHeader, '\0');
  in.read(head.data(), kMaxHeader);
  head.resize(static_cast<std::size_t>(in.gcount()));
  const std::size_t newline = head.find('\n');
  if (newline == std::string::npos || head.find('\0') < newline) {
    throw InputError(file.string() + ": no PGM/PPM header line (fakenect needs one)");
  }
  const std::uintmax_t size = fs::file_size(file);
  if (size - (newline + 1) < frame_bytes) {
    throw InputError(file.string() + ": holds " + std::to_string(size - (newline + 1)) +
                     " bytes after its header, a 640x480 frame needs " +
                     std::to_string(frame_bytes));
  }
}

}  // namespace

FakenectDumpSummary CheckFakenectDump(const std::string& dump) {
  const fs::path root(dump);
  const std::string index_path = (root / "INDEX.txt").string();
  if (!IsRegularFile(root / "INDEX.txt")) throw InputError(index_path + ": not found");
  std::ifstream index(index_path, std::ios::binary);
  static const std::regex kName(R"(([dra])-([0-9]+(\.[0-9]*)?)-([0-9]{1,10})[.-][A-Za-z0-9_.-]+)");
  FakenectDumpSummary summary;
  double first = 0, previous = 0;
  int line_number = 0;
  for (std::string line; std::getline(index, line) && !line.empty();) {
    const std::string where = index_path + ": line " + std::to_string(++line_number);
    std::smatch m;
    // std::regex recurses once a character: a record name is a file name, at most 255.
    if (line.size() > 255 || !std::regex_match(line, m, kName)) {
      throw InputError(where + ": not a fakenect record name (TYPE-WALLTIME-TIMESTAMP.EXT)");
    }
    const double walltime = std::stod(m[2].str());
    if (std::stoull(m[4].str()) > UINT32_MAX)
      throw InputError(where + ": timestamp beyond 32 bits");
    if (summary.records > 0 && std::fabs(walltime - previous) > kFakenectMaxGapS) {
      throw InputError(where + ": walltime " + m[2].str() + " is more than " +
                       std::to_string(static_cast<int>(kFakenectMaxGapS)) +
                       " s from the previous record's (fakenect would sleep the gap)");
    }
    if (summary.records == 0) first = walltime;
    previous = walltime;
    const fs::path file = root / line;
    if (!IsRegularFile(file)) throw InputError(where + ": lists " + line + ", which is missing");
    if (m[1] == "d") CheckFrameFile(file, kDepthBytes), ++summary.depth_frames;
    if (m[1] == "r") CheckFrameFile(file, kRgbBytes), ++summary.rgb_frames;
    ++summary.records;
  }
  summary.seconds = previous - first;
  return summary;
}

}  // namespace floorbench::hw

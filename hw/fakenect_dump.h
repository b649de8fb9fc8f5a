// What Debian's fakenect needs of a dump before it is replayed. fakenect (libfreenect 0.5.x,
// fakenect/fakenect.c) trusts its dump: it exits the process on a listed file it cannot open or a
// frame without a header line, reads past a frame's end when the file is short, and sleeps the
// walltime difference between records, however large. So every dump is checked here first.
#pragma once

#include <string>

namespace floorbench::hw {

// The largest gap between consecutive records' walltimes a replay accepts: fakenect sleeps it.
inline constexpr double kFakenectMaxGapS = 10.0;

struct FakenectDumpSummary {
  int depth_frames = 0;  // 'd' records
  int rgb_frames = 0;    // 'r' records
  int records = 0;       // every line of INDEX.txt up to the first empty one, as fakenect reads it
  double seconds = 0;    // first to last record's walltime
};

// Checks DUMP/INDEX.txt and every file it lists: names TYPE-WALLTIME-TIMESTAMP.EXT with TYPE d, r
// or a, walltimes finite and at most kFakenectMaxGapS apart, files regular and inside the dump,
// depth (d) and colour (r) files a header line then at least one 640x480 frame (uint16 or RGB).
// Throws InputError naming INDEX.txt or the file and the problem.
FakenectDumpSummary CheckFakenectDump(const std::string& dump);

}  // namespace floorbench::hw

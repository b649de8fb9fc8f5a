// The floorbench command line as a library: what the floorbench binary runs, callable in process.
#pragma once

#include <string>
#include <vector>

namespace floorbench::cli {

// Parses the command line, runs the chosen subcommand and returns the exit code: the command's own
// (0 done, 1 no ground model in some frame), 0 for --help, 2 for a command line CLI11 rejects or
// bad input (an InputError, printed as one line "floorbench: error: ..."), 3 for any other
// exception ("floorbench: internal error: ..."). Help and errors go to stdout and stderr.
int Main(int argc, char** argv);

// The same for the words after the program name, e.g. {"demo", "--out", "folder"}.
int Run(const std::vector<std::string>& args);

}  // namespace floorbench::cli

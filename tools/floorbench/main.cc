// floorbench: ground-plane detection test bench. One binary, one subcommand per job.
#include "core/types.h"
#include "tools/floorbench/cli.h"

int main(int argc, char** argv) {
  floorbench::KeepFreedMemoryMapped();
  return floorbench::cli::Main(argc, argv);
}

// floorbench: ground-plane detection test bench. One binary, one subcommand per job.
#include <malloc.h>

#include "tools/floorbench/cli.h"

int main(int argc, char** argv) {
  // Image-sized buffers stay mapped from frame to frame: on some VMs each fresh page costs ~15 us.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  return floorbench::cli::Main(argc, argv);
}

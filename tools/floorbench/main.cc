// floorbench: ground-plane detection test bench. One binary, one subcommand per job.
#include "tools/floorbench/cli.h"

int main(int argc, char** argv) { return floorbench::cli::Main(argc, argv); }

// floorbench experiment homography: the monocular paper's Fig. 3 comparison (the constrained
// searches against the dominant homography) on the monocular recipes, with a report.
#pragma once

#include <string>
#include <vector>

namespace floorbench::cli {

struct HomographyExperimentArgs {
  std::string out, data, scenes;  // data: "" = OUT/data
  int frames = 0;                 // > 0: at most this many frames per shot
  std::vector<std::string> set;   // homography.KEY=VALUE
  int stride = 3;                 // pairs (i, i + stride): 5 pairs a second at 15 fps
};

int RunHomographyExperiment(const HomographyExperimentArgs& args);

}  // namespace floorbench::cli

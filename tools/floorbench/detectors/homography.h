// The homography detector's calibration made from an R1 in memory, for callers that know it
// without a file (the simulator's truth in floorbench homography --dataset).
#pragma once

#include <string>

#include "core/ground_homography.h"
#include "tools/floorbench/detectors/registry.h"

namespace floorbench::detectors {

// What the "homography" detector's calibration->read makes of an R1.json, from `r1` itself;
// `source` names it in reports ("truth: frame 0's pose"). Throws OptionError for a bad R1.
Calibration HomographyCalibration(LevelRotation r1, const std::string& source);

}  // namespace floorbench::detectors

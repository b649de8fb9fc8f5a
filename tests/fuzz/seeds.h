// Each harness's seed corpus: inputs its reader accepts, from the repository's own files or
// written by floorbench itself (a tiny rendered dataset, a recording of it, its writers' files).
#pragma once

#include <string>
#include <vector>

namespace floorbench::fuzz {

using Seeds = std::vector<std::string>;
Seeds DepthFrameSeeds();
Seeds IntrinsicsSeeds();
Seeds GlbSeeds();
Seeds GltfSeeds();
Seeds SceneSpecSeeds();
Seeds RecipeSeeds();
Seeds RigSeeds();
Seeds TrajectorySeeds();
Seeds SensorModelSeeds();
Seeds SweepSpecSeeds();
Seeds ReferenceCurveSeeds();
Seeds R1Seeds();
Seeds SequenceSeeds();
Seeds OptionsFileSeeds();
Seeds TumFolderSeeds();
Seeds FolderSourceSeeds();
Seeds FakenectDumpSeeds();
Seeds SimDeviceUriSeeds();

}  // namespace floorbench::fuzz

#include "core/types.h"

namespace floorbench {

std::string_view StatusName(Status status) {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kNoValidDepth:
      return "no_valid_depth";
    case Status::kTooFewPoints:
      return "too_few_points";
    case Status::kFitFailed:
      return "fit_failed";
    case Status::kNoGroundFound:
      return "no_ground_found";
    case Status::kDegenerate:
      return "degenerate";
  }
  return "unknown";
}

}  // namespace floorbench

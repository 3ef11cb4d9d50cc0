#include "tangible/collision/contact_detector.h"

namespace tangible {

const char* to_string(DetectPath path) {
  switch (path) {
    case DetectPath::kFree: return "free";
    case DetectPath::kEntered: return "entered";
    case DetectPath::kTracked: return "tracked";
    case DetectPath::kReleased: return "released";
    case DetectPath::kInvalidInput: return "invalid_input";
  }
  return "free";
}

const char* to_string(CollisionResponse response) {
  switch (response) {
    case CollisionResponse::kGodObject: return "god-object";
    case CollisionResponse::kPaper: return "paper";
  }
  return "god-object";
}

ContactDetector::ContactDetector(const HapticMesh& mesh, const UniformGrid& grid, const CollisionOptions& options) {
  if (options.response == CollisionResponse::kPaper)
    paper_.emplace(mesh, grid);
  else
    god_.emplace(mesh, grid, options.god_object);
}

}  // namespace tangible

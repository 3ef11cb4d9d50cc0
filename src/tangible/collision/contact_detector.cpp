#include "tangible/collision/contact_detector.h"

namespace tangible {

const char* to_string(CollisionResponse response) {
  switch (response) {
    case CollisionResponse::kGodObject: return "god-object";
    case CollisionResponse::kPaper: return "paper";
  }
  return "god-object";
}

ContactDetector::ContactDetector(const HapticMesh& mesh, const UniformGrid& grid, const CollisionOptions& options,
                                 const SurfaceCells* surface_cells) {
  if (options.response == CollisionResponse::kPaper)
    paper_.emplace(mesh, grid, options.paper, surface_cells);
  else
    god_.emplace(mesh, grid, options.god_object);
}

}  // namespace tangible

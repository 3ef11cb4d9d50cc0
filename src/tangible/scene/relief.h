// The relief of a view (issue 23): a height field over the view's pixel grid, in its camera's
// frame, that makes the whole photo tangible, not only what the mesh covers. Each pixel's
// depth (along the camera's z axis) comes from, in this order:
//   1. the mesh (the view's faces rendered into the grid by a z-buffer) plus an offset behind
//      it, so the mesh stays what is touched and the relief joins it with no gap;
//   2. else the view's depth map (e.g. MVE dmrecon's depth-L*.mvei, io/mvei.h);
//   3. else (Source::kFill) a push-pull fill in inverse depth from the known pixels, and a
//      backdrop behind everything for pixels far from any known depth (sky).
// Occlusion edges: two depths are across one when the nearer one's inverse depth exceeds the
// farther one's by more than a fixed ratio (relief.cpp: kOcclusionRatio). The fill never
// averages across such an edge; it takes the far side's depth, so a hole beside a foreground
// object gets the background's depth and the edge stays a steep wall.
// Silhouettes: a pixel the mesh does not cover, beside one it covers, is kept at least as deep
// as that neighbour's relief, so the relief does not poke in front of the mesh where the mesh
// covers part of a grid cell.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "tangible/core/expected.h"
#include "tangible/core/types.h"
#include "tangible/io/mvei.h"
#include "tangible/mesh/triangle_mesh.h"
#include "tangible/scene/camera.h"

namespace tangible {

struct ReliefOptions {
  // kDepth: mesh and depth map only, pixels without either have no relief; kFill: every pixel.
  enum class Source : std::uint8_t { kDepth, kFill };
  Source source = Source::kFill;
  // The grid; 0 x 0: the depth map's size (after depth_map_turns), or without a depth map the
  // photo's size scaled so its longer side is kDefaultReliefSide pixels (or the photo's size
  // when it is smaller).
  std::uint32_t grid_width = 0, grid_height = 0;
  // Quarter turns clockwise that bring the stored depth map to the camera's layout (a view
  // turned upright: View::upright_turns).
  int depth_map_turns = 0;
};

// The longer side of a grid without depth map, in pixels (dmrecon's scale-2 maps of a 2016
// pixel photo have this size).
inline constexpr std::uint32_t kDefaultReliefSide = 504;

// Where a pixel's depth came from.
enum class ReliefSource : std::uint8_t { kNone = 0, kMesh = 1, kDepthMap = 2, kFill = 3, kBackdrop = 4 };

struct Relief {
  std::uint32_t width = 0, height = 0;  // the grid
  // The view's camera with its pinhole intrinsics scaled to the grid (fx, cx by width / photo
  // width, fy, cy by height / photo height); pixel (i, j) has its centre at (i + 0.5, j + 0.5).
  ViewCamera camera;
  // Per pixel, rows top to bottom: the relief's z in the camera frame (0 where kNone), its
  // source, and the mesh's own z where the mesh covers the pixel centre (0 elsewhere).
  std::vector<float> depth;
  std::vector<ReliefSource> source;
  std::vector<float> mesh_depth;
  double offset = 0;          // how far the relief lies behind the mesh along z (world units)
  double backdrop_depth = 0;  // the z of the backdrop (0 when no pixel has it)

  std::size_t index(std::uint32_t x, std::uint32_t y) const { return std::size_t{y} * width + x; }
  // The camera-frame point of grid pixel (x, y) at its relief depth.
  Vec3d camera_point(std::uint32_t x, std::uint32_t y) const {
    return camera.camera_from_ideal_pixel({x + 0.5, y + 0.5}, depth[index(x, y)]);
  }
};

// Builds the relief of the view seen by `camera` (its photo's camera: intrinsics of the photo
// as shown, undistorted). positions: 3 floats per vertex; faces: 3 vertex ids each; view_faces:
// the faces of this view (ViewSetup::faces), the only ones rendered. depth_map: may be null.
// Errors: a camera without image size or focal length, a mesh whose arrays are not triples or
// whose view faces name missing vertices, a depth map whose aspect is not the photo's, a grid
// over kMveiMaxPixels.
Expected<Relief> build_relief(const ViewCamera& camera, std::span<const float> positions,
                              std::span<const std::uint32_t> faces, std::span<const FaceId> view_faces,
                              const DepthImage* depth_map, const ReliefOptions& options = {});

// The relief as a triangle mesh in world coordinates: one vertex per grid pixel (index
// y * width + x, at its centre's ray at its depth, whatever its source), two triangles per grid
// cell split along the shorter 3D diagonal, front faces toward the camera. A cell with a
// kNone corner (Source::kDepth) gets a triangle only where all of its three corners have depth;
// a kNone pixel's vertex is then unreferenced (it lies at the camera centre).
TriangleMesh relief_mesh(const Relief& relief);

// Fractions of the grid's pixels (pixel-centre rays) that are tangible: by the mesh alone (the
// mesh covers the pixel centre), and by the mesh and the relief (the mesh covers it, or it is a
// corner of a relief triangle).
double mesh_tangible_fraction(const Relief& relief);
double relief_tangible_fraction(const Relief& relief);

}  // namespace tangible

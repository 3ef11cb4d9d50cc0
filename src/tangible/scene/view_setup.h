// Everything one view needs when the user switches to it (Sec. 3.1, Fig. 3, Fig. 9b): the
// faces in its frustum, near/far fitted to them, the two matrices and the workspace map.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "tangible/core/expected.h"
#include "tangible/io/scene_data.h"
#include "tangible/scene/camera.h"
#include "tangible/scene/registration.h"
#include "tangible/scene/view_subset.h"
#include "tangible/scene/workspace.h"
#include "tangible/spatial/uniform_grid.h"

namespace tangible {

struct ViewSetup {
  ViewCamera camera;                 // the view's photo camera
  std::vector<FaceId> faces;         // faces in the frustum, sorted
  DepthRange depth;                  // fitted to `faces`
  Eigen::Matrix4d modelview;         // eq. 2
  Eigen::Matrix4d projection;        // eq. 3-6, y flipped for OpenGL (opengl_projection_matrix)
  WorkspaceMap workspace;            // Fig. 3, zoom 1
  std::vector<Vec3d> center_points;  // points_at_image_center of `faces` (surface_depth_at_center)
  ViewSubsetStats stats;
};

// For a registered view and the mesh the grid was built over (positions: 3 floats per vertex,
// faces: 3 vertex ids each). An error when no part of the mesh is in front of the camera
// inside the image. The frustum used for the subset has its near plane at `min_depth`.
Expected<ViewSetup> setup_view(const View& view, std::span<const float> positions, std::span<const std::uint32_t> faces,
                               const UniformGrid& grid, const DeviceBox& box = {}, double min_depth = 1e-6);

}  // namespace tangible

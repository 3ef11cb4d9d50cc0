#include "tangible/scene/view_setup.h"

namespace tangible {

Expected<ViewSetup> setup_view(const View& view, std::span<const float> positions, std::span<const std::uint32_t> faces,
                               const UniformGrid& grid, const DeviceBox& box, double min_depth) {
  (void)grid;  // kept in the signature: the view's setup is of a mesh and its grid together
  const std::string where = "view " + std::to_string(view.id) + " (" + view.name + ")";
  if (!view.registered) return make_error(where + " has no camera (not registered)");
  ViewSetup s;
  // The frustum of the photo as shown: undistorted, so the pinhole part of its camera.
  s.camera = ViewCamera(view.camera.pinhole(), view.camera_R_world, view.camera_t_world);
  s.faces = faces_in_frustum(positions, faces, view_frustum(s.camera, min_depth), &s.stats);
  const std::optional<DepthRange> depth = fit_depth_range(s.camera, positions, faces, s.faces);
  if (s.faces.empty() || !depth)
    return make_error(where + ": no part of the mesh is in front of the camera in the image");
  s.depth = *depth;
  s.modelview = modelview_matrix(s.camera);
  s.projection = opengl_projection_matrix(s.camera.intrinsics(), s.depth.z_near, s.depth.z_far);
  Vec3d lo, hi;
  if (!visible_box_in_camera(s.camera, positions, faces, s.faces, s.depth, lo, hi)) {
    // Faces cross the frustum but no vertex lies in it: fall back to the depth range on the axis.
    lo = hi = Vec3d(0, 0, 0.5 * (s.depth.z_near + s.depth.z_far));
  }
  s.workspace = WorkspaceMap::fit(s.camera, lo, hi, box);
  s.center_points = points_at_image_center(s.camera, positions, faces, s.faces);
  return s;
}

}  // namespace tangible

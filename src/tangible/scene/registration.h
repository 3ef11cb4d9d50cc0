// The matrices that register the mesh with a photo (paper Sec. 3.1, eq. 2-6): modelview from
// the camera pose, projection from the calibration, near and far fitted to the mesh in view.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include <Eigen/Core>

#include "tangible/core/types.h"
#include "tangible/scene/camera.h"

namespace tangible {

// Eq. 2: M_mol = [R t; 0 1], world to camera (x right, y down, z forward, as MVE and COLMAP).
Eigen::Matrix4d modelview_matrix(const ViewCamera& camera);

// Eq. 3-6 exactly as printed, from MVE's normalised values: f (focal length over the larger
// image side), the principal point (pp_x, pp_y) as fractions of the image, and the image size.
// aspect = W / H; alpha_x = 1 and alpha_y = aspect when aspect > 1, else 1 / aspect and 1.
// Clip w = z_camera; z_near maps to NDC z = -1 and z_far to +1. NDC y points DOWN the image.
Eigen::Matrix4d projection_matrix_eq3(double f, double pp_x, double pp_y, double width, double height, double z_near,
                                      double z_far);

// The same matrix from pixel intrinsics (the pinhole part): row 0 = (2 fx / W, 0, 2 cx / W - 1, 0),
// row 1 = (0, 2 fy / H, 2 cy / H - 1, 0). It equals eq. 3 for MVE's calibration and also covers
// a pixel aspect other than 1 and COLMAP's cameras. NDC y points DOWN the image.
Eigen::Matrix4d projection_matrix(const Intrinsics& k, double z_near, double z_far);

// The y flip of Sec. 3.1 ("the origin of the image is top-left in MVE, bottom-left in
// OpenGL"): the ONE place tangible applies it. It negates the second row of the projection, so
// NDC y points up as OpenGL wants, and a pixel (u, v) of the photo is at NDC
// (2u / W - 1, 1 - 2v / H). The flip mirrors the image, so triangle winding on screen is
// reversed: a renderer that culls must swap its front face (glFrontFace(GL_CW)).
Eigen::Matrix4d opengl_projection_matrix(const Intrinsics& k, double z_near, double z_far);

struct DepthRange {
  double z_near = 0, z_far = 0;  // camera z, 0 < z_near < z_far
};

// Near and far planes fitted to the mesh's depth range in the view: the smallest and largest
// camera z of the vertices of `subset` (face ids into `faces`, 3 vertex ids each, positions 3
// floats per vertex) that lie in front of the camera, widened by `margin` (a fraction of the
// range). z_near is at least z_far / 10^4, so the depth buffer keeps its precision. nullopt
// when no vertex of the subset is in front of the camera.
std::optional<DepthRange> fit_depth_range(const ViewCamera& camera, std::span<const float> positions,
                                          std::span<const std::uint32_t> faces, std::span<const FaceId> subset,
                                          double margin = 0.01);

// The NDC z in [-1, 1] of a camera depth under projection_matrix(k, near, far).
double ndc_depth(double z_camera, const DepthRange& range);

}  // namespace tangible

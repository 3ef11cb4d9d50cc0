// The shared real reconstruction (../shared/data/monstree): MVE scene and COLMAP model.
// Reprojection of the sparse points, mesh coverage of the photo, clipping, workspace.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>

#include <gtest/gtest.h>

#include "../support/test_support.h"
#include "tangible/io/colmap_model.h"
#include "tangible/io/mesh_file.h"
#include "tangible/scene/alignment.h"
#include "tangible/scene/scene.h"
#include "tangible/scene/view_setup.h"
#include "tangible/scene/walkthrough.h"

namespace tangible {
namespace {

std::string monstree() { return (test::shared_data() / "monstree").string(); }

const Scene& mve_scene() {
  static const Scene scene = [] {
    Expected<Scene> s = load_scene(monstree());
    if (!s) ADD_FAILURE() << s.error().message();
    return s ? std::move(*s) : Scene{};
  }();
  return scene;
}

// As stored (MVE's own layout, before the views are turned upright): the calibration and the
// image sizes that MVE's files give.
const Scene& stored_mve_scene() {
  static const Scene scene = [] {
    SceneLoadOptions options;
    options.upright = false;
    Expected<Scene> s = load_scene(monstree(), options);
    if (!s) ADD_FAILURE() << s.error().message();
    return s ? std::move(*s) : Scene{};
  }();
  return scene;
}

struct MeshAndGrid {
  TriangleMesh mesh;
  UniformGrid grid;
};
const MeshAndGrid& mesh_and_grid() {
  static const MeshAndGrid m = [] {
    MeshAndGrid out;
    Expected<TriangleMesh> mesh = read_ply(mve_scene().mesh_path);
    if (!mesh) {
      ADD_FAILURE() << mesh.error().message();
      return out;
    }
    out.mesh = std::move(*mesh);
    out.grid = build_uniform_grid(out.mesh.positions, out.mesh.faces, GridBuildOptions{});
    return out;
  }();
  return m;
}

TEST(SharedMveScene, LoadsAllViewsWithMveCalibration) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  const Scene& s = stored_mve_scene();
  ASSERT_EQ(s.views.size(), 23u);
  EXPECT_EQ(s.registered_view_count(), 23u);
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
  const View& v = s.views[0];
  EXPECT_EQ(v.name, "IMG_1025");
  EXPECT_EQ(v.camera.width, 2016u);
  EXPECT_EQ(v.camera.height, 1512u);
  EXPECT_DOUBLE_EQ(v.camera.fx, 0.8155950308 * 2016);
  EXPECT_DOUBLE_EQ(v.camera.fy, 0.8155950308 * 2016);
  EXPECT_DOUBLE_EQ(v.camera.cx, 1008);
  EXPECT_DOUBLE_EQ(v.camera.cy, 756);
  EXPECT_DOUBLE_EQ(v.features_camera.distortion[0], 0.05078678951);
  EXPECT_EQ(std::filesystem::path(s.mesh_path).filename(), "surface-L3-clean.ply");
  EXPECT_EQ(s.points.size(), 14221u);
}

// Each view's exif.blob: 19 of the 23 iPhone photos are portraits stored sideways (6), four
// are landscapes (1), as the shared data's README lists them.
TEST(SharedMveScene, ReadsEachViewsExifOrientation) {
  TANGIBLE_REQUIRE_SHARED("monstree/views/view_0000.mve/exif.blob");
  const Scene& s = mve_scene();
  std::uint32_t sideways = 0;
  for (const View& v : s.views) {
    const bool landscape = v.name == "IMG_1047" || v.name == "IMG_1049" || v.name == "IMG_1050" || v.name == "IMG_1051";
    EXPECT_EQ(v.exif_orientation, landscape ? 1 : 6) << v.name;
    sideways += v.exif_orientation == 6 ? 1 : 0;
  }
  EXPECT_EQ(sideways, 19u);
}

TEST(SharedMveScene, SparsePointsReprojectOntoTheirFeatures) {
  TANGIBLE_REQUIRE_SHARED("monstree/prebundle.sfm");
  const AlignmentReport r = compute_alignment(mve_scene());
  std::cout << "[ MVE      ] " << r.observations << " observations at 2016x1512: median " << r.all.median_px
            << " px, p95 " << r.all.p95_px << " px, mean " << r.all.mean_px << " px\n";
  EXPECT_GT(r.observations, 50000u);
  EXPECT_EQ(r.behind_camera, 0u);
  EXPECT_LT(r.all.median_px, 1.0);
  EXPECT_LT(r.all.p95_px, 3.0);
  for (const ViewAlignment& v : r.views) EXPECT_LT(v.errors.median_px, 1.5) << v.name;
}

TEST(SharedColmapModel, MeanErrorMatchesWhatColmapReports) {
  TANGIBLE_REQUIRE_SHARED("monstree/colmap/points3D.txt");
  SceneLoadOptions options;
  options.require_images = false;
  Expected<Scene> s = load_scene(monstree() + "/colmap", options);
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_EQ(s->format, SceneFormat::kColmap);
  EXPECT_EQ(s->views.size(), 23u);
  const AlignmentReport r = compute_alignment(*s);
  std::cout << "[ COLMAP   ] " << r.points << " points, " << r.observations << " observations at 4032x3024: mean "
            << r.mean_px << " px (COLMAP: 1.26), per observation " << r.all.mean_px << ", median " << r.all.median_px
            << "\n";
  EXPECT_EQ(r.points, 13633u);
  EXPECT_NEAR(r.mean_px, 1.26, 0.05 * 1.26);
  // COLMAP's own per-point errors average to the same figure.
  double reported = 0;
  for (const SparsePoint& p : s->points) reported += p.reported_error_px;
  EXPECT_NEAR(r.mean_px, reported / static_cast<double>(s->points.size()), 1e-3);
}

TEST(SharedColmapModel, BinaryCopyGivesTheSameAlignment) {
  TANGIBLE_REQUIRE_SHARED("monstree/colmap/points3D.txt");
  Expected<ColmapModel> text = read_colmap_model(monstree() + "/colmap");
  ASSERT_TRUE(text);
  test::TempDir dir;
  ASSERT_TRUE(write_colmap_binary(dir.path().string(), *text));
  SceneLoadOptions options;
  options.require_images = false;
  Expected<Scene> a = load_scene(monstree() + "/colmap", options);
  Expected<Scene> b = load_scene(dir.path().string(), options);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(compute_alignment(*a).mean_px, compute_alignment(*b).mean_px);
}

// A z-buffer of the mesh at 1/8 of the photo's size: camera depth per pixel, +inf where empty.
std::vector<double> depth_raster(const ViewCamera& cam, const TriangleMesh& mesh, int w, int h, double scale) {
  std::vector<double> depth(static_cast<std::size_t>(w) * static_cast<std::size_t>(h),
                            std::numeric_limits<double>::infinity());
  for (std::uint32_t f = 0; f < mesh.face_count(); ++f) {
    Eigen::Vector2d p[3];
    double inv_z[3];
    bool ok = true;
    for (int c = 0; c < 3; ++c) {
      const Vec3d x = cam.camera_from_world(mesh.position(mesh.faces[3 * f + c]).cast<double>());
      if (x.z() <= 1e-6) ok = false;
      p[c] = cam.ideal_pixel_from_camera(x) * scale;
      inv_z[c] = 1.0 / x.z();
    }
    if (!ok) continue;
    const double area = (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x();
    if (area == 0) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({p[0].x(), p[1].x(), p[2].x()}))));
    const int x1 = std::min(w - 1, static_cast<int>(std::ceil(std::max({p[0].x(), p[1].x(), p[2].x()}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({p[0].y(), p[1].y(), p[2].y()}))));
    const int y1 = std::min(h - 1, static_cast<int>(std::ceil(std::max({p[0].y(), p[1].y(), p[2].y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d q(x + 0.5, y + 0.5);
        double b[3];
        for (int c = 0; c < 3; ++c) {
          const Eigen::Vector2d& a0 = p[(c + 1) % 3];
          const Eigen::Vector2d& a1 = p[(c + 2) % 3];
          b[c] = ((a1 - a0).x() * (q - a0).y() - (a1 - a0).y() * (q - a0).x()) / area;
        }
        if (b[0] < 0 || b[1] < 0 || b[2] < 0) continue;
        const double z = 1.0 / (b[0] * inv_z[0] + b[1] * inv_z[1] + b[2] * inv_z[2]);  // perspective-correct
        double& d = depth[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)];
        d = std::min(d, z);
      }
  }
  return depth;
}

// Where the photo shows each sparse point of a view: its feature, undistorted to the photo.
struct SeenPoint {
  Vec3d world;
  Eigen::Vector2d pixel;  // in the undistorted photo
};
std::vector<SeenPoint> seen_in_view(const Scene& s, std::uint32_t view) {
  std::vector<SeenPoint> out;
  const ViewCamera features = ViewCamera::of_features(s.views[view]);
  for (const SparsePoint& p : s.points)
    for (std::uint32_t i = 0; i < p.observation_count; ++i) {
      const Observation& o = s.observations[p.first_observation + i];
      if (o.view == view) out.push_back({p.position, features.ideal_from_distorted_pixel({o.x, o.y})});
    }
  return out;
}

TEST(SharedMveScene, UpIsAnImageAxisOfEveryCamera) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  // Every camera has an image axis close to up. README: 4 photos have EXIF "Horizontal", the
  // other 19 are stored turned by 90 degrees. Where y is the axis, up is -y (image y is down);
  // turned upright (the default), it is for all 23.
  for (const bool upright : {false, true}) {
    const Scene& s = upright ? mve_scene() : stored_mve_scene();
    const Vec3d up = estimate_up(s);
    int y_up = 0;
    for (const View& v : s.views) {
      const Vec3d x = v.camera_R_world.row(0).transpose(), y = v.camera_R_world.row(1).transpose();
      EXPECT_GT(std::max(std::abs(x.dot(up)), std::abs(y.dot(up))), 0.8) << v.name;
      if (std::abs(y.dot(up)) > std::abs(x.dot(up))) {
        ++y_up;
        EXPECT_GT(-y.dot(up), 0.8) << v.name;
      }
    }
    EXPECT_EQ(y_up, upright ? 23 : 4);
  }
}

TEST(SharedMveScene, MeshDepthIsDefinedWhereThePhotoShowsTheObject) {
  TANGIBLE_REQUIRE_SHARED("monstree/surface-L3-clean.ply");
  const Scene& s = stored_mve_scene();
  const std::uint32_t view = 5;
  const ViewCamera cam = ViewCamera::of_photo(s.views[view]);
  const int w = 252, h = 189;  // 2016x1512 / 8
  const std::vector<double> depth = depth_raster(cam, mesh_and_grid().mesh, w, h, 1.0 / 8);
  std::size_t covered = 0, agree = 0;
  const std::vector<SeenPoint> seen = seen_in_view(s, view);
  for (const SeenPoint& p : seen) {
    const int x = static_cast<int>(p.pixel.x() / 8), y = static_cast<int>(p.pixel.y() / 8);
    if (x < 0 || y < 0 || x >= w || y >= h) continue;
    const double d = depth[static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)];
    if (!std::isfinite(d)) continue;
    ++covered;
    agree += std::abs(d - cam.camera_from_world(p.world).z()) < 0.05 * d ? 1 : 0;
  }
  std::cout << "[ coverage ] view 5: " << covered << " of " << seen.size() << " observed points on rendered depth, "
            << agree << " within 5 % of it\n";
  EXPECT_GT(seen.size(), 1000u);
  EXPECT_GT(static_cast<double>(covered), 0.9 * static_cast<double>(seen.size()));
  EXPECT_GT(static_cast<double>(agree), 0.8 * static_cast<double>(seen.size()));
}

TEST(SharedMveScene, ViewSubsetEqualsBruteForce) {
  TANGIBLE_REQUIRE_SHARED("monstree/surface-L3-clean.ply");
  const Scene& s = mve_scene();
  const MeshAndGrid& m = mesh_and_grid();
  for (const std::uint32_t view : {0u, 5u, 17u}) {
    const ViewCamera cam = ViewCamera::of_photo(s.views[view]);
    const Frustum fr = view_frustum(cam, 1e-6);
    ViewSubsetStats stats;
    const std::vector<FaceId> got = faces_in_frustum(m.mesh.positions, m.mesh.faces, fr, &stats);
    std::vector<FaceId> want;
    for (std::uint32_t f = 0; f < m.mesh.face_count(); ++f) {
      const auto v = [&](int c) -> Vec3d { return m.mesh.position(m.mesh.faces[3 * f + c]).cast<double>(); };
      if (triangle_intersects_frustum(fr, v(0), v(1), v(2))) want.push_back(f);
    }
    EXPECT_EQ(got, want) << "view " << view;
    EXPECT_GT(want.size(), 1000u);
    EXPECT_LT(stats.faces_tested, m.mesh.face_count() / 100);  // exact clipping only near the borders
    std::cout << "[ clipping ] view " << view << ": " << got.size() << " of " << m.mesh.face_count() << " faces, "
              << stats.faces_accepted << " by a vertex inside, " << stats.faces_rejected << " dropped by a plane, "
              << stats.faces_tested << " clipped\n";
  }
}

TEST(SharedMveScene, WorkspaceTakesAMeshPointToThePixelThatShowsIt) {
  TANGIBLE_REQUIRE_SHARED("monstree/surface-L3-clean.ply");
  const Scene& s = stored_mve_scene();
  const MeshAndGrid& m = mesh_and_grid();
  const std::uint32_t view = 5;
  Expected<ViewSetup> setup = setup_view(s.views[view], m.mesh.positions, m.mesh.faces, m.grid);
  ASSERT_TRUE(setup) << setup.error().message();
  EXPECT_GT(setup->depth.z_near, 0);
  // Sparse points lie on the surface: through device space and back to the screen they land
  // on their features in the (undistorted) photo.
  std::vector<double> errors;
  for (const SeenPoint& p : seen_in_view(s, view)) {
    const Vec3d device = setup->workspace.device_from_world(p.world);
    errors.push_back((setup->workspace.ideal_pixel_from_device(device) - p.pixel).norm());
    // And the OpenGL matrices put it on the same pixel.
    const Eigen::Vector4d clip = setup->projection * setup->modelview * p.world.homogeneous();
    const Eigen::Vector2d gl((clip.x() / clip.w() + 1) / 2 * 2016, (1 - clip.y() / clip.w()) / 2 * 1512);
    ASSERT_LT((gl - setup->workspace.ideal_pixel_from_device(device)).norm(), 1e-6);
  }
  std::sort(errors.begin(), errors.end());
  ASSERT_FALSE(errors.empty());
  EXPECT_LT(errors[errors.size() / 2], 1.0);
  // The device box holds the visible mesh (in the image, within the depth range).
  Vec3d lo, hi;
  ASSERT_TRUE(visible_box_in_camera(setup->camera, m.mesh.positions, m.mesh.faces, setup->faces, setup->depth, lo, hi));
  const WorkspaceMap& ws = setup->workspace;
  const Vec3d box_lo = ws.box_center_camera() - ws.box_half_extent_camera();
  const Vec3d box_hi = ws.box_center_camera() + ws.box_half_extent_camera();
  EXPECT_TRUE((box_lo.array() <= lo.array() + 1e-9).all() && (hi.array() <= box_hi.array() + 1e-9).all())
      << "box " << box_lo.transpose() << " .. " << box_hi.transpose() << ", visible " << lo.transpose() << " .. "
      << hi.transpose();
  EXPECT_GT(box_lo.z(), 0);
}

}  // namespace
}  // namespace tangible

// The relief of a view (scene/relief.h): synthetic planes and depth maps where every depth is
// known, and the shared monstree scene with its dmrecon depth maps, struck by rays.
#include "tangible/scene/relief.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <numeric>

#include <gtest/gtest.h>

#include "../support/test_support.h"
#include "tangible/collision/god_object.h"
#include "tangible/collision/pop_through_oracle.h"
#include "tangible/collision/ray_triangle.h"
#include "tangible/io/mesh_file.h"
#include "tangible/scene/scene.h"
#include "tangible/scene/scene_session.h"
#include "tangible/scene/view_relief.h"
#include "tangible/scene/view_setup.h"
#include "tangible/spatial/uniform_grid.h"

namespace tangible {
namespace {

constexpr std::uint32_t kW = 64, kH = 48;

// A 64 x 48 pinhole camera, fx = fy = 50, principal point in the middle.
Intrinsics small_camera(std::uint32_t w = kW, std::uint32_t h = kH) {
  Intrinsics k;
  k.width = w, k.height = h;
  k.fx = k.fy = 50.0 * w / kW;
  k.cx = w / 2.0, k.cy = h / 2.0;
  return k;
}

// A camera at the origin looking along +z (world = camera frame).
ViewCamera identity_camera(const Intrinsics& k = small_camera()) {
  return {k, Eigen::Matrix3d::Identity(), Vec3d::Zero()};
}

// The plane z = depth (camera frame) over x in [x0, x1], y in [y0, y1], as an n x n grid of
// quads, in world coordinates of `cam`; front toward the camera.
TriangleMesh plane(const ViewCamera& cam, double depth, double x0, double x1, double y0, double y1, int n = 10) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const Vec3d w = cam.world_from_camera({x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * j / n, depth});
      for (int c = 0; c < 3; ++c) m.positions.push_back(static_cast<float>(w[c]));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::uint32_t a = static_cast<std::uint32_t>(j * (n + 1) + i), b = a + 1,
                          c = a + static_cast<std::uint32_t>(n + 1), d = c + 1;
      m.faces.insert(m.faces.end(), {a, c, b, b, c, d});
    }
  return m;
}

std::vector<FaceId> all_faces(const TriangleMesh& m) {
  std::vector<FaceId> f(m.face_count());
  std::iota(f.begin(), f.end(), 0u);
  return f;
}

// A depth map of the camera-frame depth z(x, y) at w x h, stored as MVE does: the distance
// along the pixel centre's ray.
template <typename ZOf>
DepthImage ray_depth_map(const Intrinsics& photo, std::uint32_t w, std::uint32_t h, ZOf z_of) {
  DepthImage d{w, h, std::vector<float>(std::size_t{w} * h), true};
  const double fx = photo.fx * w / photo.width, fy = photo.fy * h / photo.height;
  const double cx = photo.cx * w / photo.width, cy = photo.cy * h / photo.height;
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) {
      const double z = z_of(x, y);
      const double rx = (x + 0.5 - cx) / fx, ry = (y + 0.5 - cy) / fy;
      d.values[std::size_t{y} * w + x] = z > 0 ? static_cast<float>(z * std::sqrt(rx * rx + ry * ry + 1)) : 0.0f;
    }
  return d;
}

// The left half of the image (x < 0 at any depth), well past its other borders.
TriangleMesh left_half_plane(const ViewCamera& cam, double depth) { return plane(cam, depth, -3, -0.01, -3, 3); }

TEST(Relief, PlaneMeshOverADepthMapBehindGivesBothDepths) {
  const ViewCamera cam = identity_camera();
  const TriangleMesh mesh = left_half_plane(cam, 2);
  const DepthImage depth = ray_depth_map(cam.intrinsics(), kW, kH, [](auto, auto) { return 4.0; });
  const Expected<Relief> r = build_relief(cam, mesh.positions, mesh.faces, all_faces(mesh), &depth);
  ASSERT_TRUE(r) << r.error().message();
  ASSERT_EQ(r->width, kW);
  ASSERT_EQ(r->height, kH);
  EXPECT_GT(r->offset, 0);
  for (std::uint32_t y = 0; y < kH; ++y)
    for (std::uint32_t x = 0; x < kW; ++x) {
      const std::size_t i = r->index(x, y);
      if (x < 32) {
        ASSERT_EQ(r->source[i], ReliefSource::kMesh) << x << "," << y;
        EXPECT_NEAR(r->mesh_depth[i], 2.0, 1e-5);
        EXPECT_NEAR(r->depth[i], 2.0 + r->offset, 1e-5);
      } else {
        ASSERT_EQ(r->source[i], ReliefSource::kDepthMap) << x << "," << y;
        EXPECT_EQ(r->mesh_depth[i], 0.0f);
        EXPECT_NEAR(r->depth[i], 4.0, 1e-5) << x << "," << y;  // ray distance turned into z
      }
    }
  EXPECT_DOUBLE_EQ(mesh_tangible_fraction(*r), 0.5);
  EXPECT_DOUBLE_EQ(relief_tangible_fraction(*r), 1.0);
}

TEST(Relief, FillsAHoleInTheDepthMap) {
  const ViewCamera cam = identity_camera();
  // A tilted plane, z from 4 to 5 across the image, with a 10 x 8 hole.
  auto z_of = [](std::uint32_t x, std::uint32_t) { return 4.0 + x / 63.0; };
  auto in_hole = [](std::uint32_t x, std::uint32_t y) { return x >= 20 && x < 30 && y >= 15 && y < 23; };
  const DepthImage depth =
      ray_depth_map(cam.intrinsics(), kW, kH, [&](auto x, auto y) { return in_hole(x, y) ? 0.0 : z_of(x, y); });
  const Expected<Relief> r = build_relief(cam, {}, {}, {}, &depth);
  ASSERT_TRUE(r) << r.error().message();
  for (std::uint32_t y = 0; y < kH; ++y)
    for (std::uint32_t x = 0; x < kW; ++x) {
      const std::size_t i = r->index(x, y);
      EXPECT_EQ(r->source[i], in_hole(x, y) ? ReliefSource::kFill : ReliefSource::kDepthMap) << x << "," << y;
      EXPECT_NEAR(r->depth[i], z_of(x, y), 0.02 * z_of(x, y)) << x << "," << y;
    }
  EXPECT_EQ(r->backdrop_depth, 0);
  EXPECT_DOUBLE_EQ(mesh_tangible_fraction(*r), 0.0);
  EXPECT_DOUBLE_EQ(relief_tangible_fraction(*r), 1.0);
  // Without the fill the hole stays a hole.
  ReliefOptions depth_only;
  depth_only.source = ReliefOptions::Source::kDepth;
  const Expected<Relief> d = build_relief(cam, {}, {}, {}, &depth, depth_only);
  ASSERT_TRUE(d);
  EXPECT_EQ(std::count(d->source.begin(), d->source.end(), ReliefSource::kNone), 80);
  EXPECT_LT(relief_tangible_fraction(*d), 1.0);
  const TriangleMesh m = relief_mesh(*d);
  EXPECT_EQ(m.vertex_count(), kW * kH);
  EXPECT_LT(m.face_count(), 2 * (kW - 1) * (kH - 1));
  for (std::uint32_t f = 0; f < m.face_count(); ++f)
    for (int c = 0; c < 3; ++c) ASSERT_NE(d->source[m.faces[3 * f + c]], ReliefSource::kNone);
}

TEST(Relief, AnOcclusionEdgeStaysAWall) {
  const ViewCamera cam = identity_camera();
  // A foreground at z = 2 on the left, a background at z = 6 on the right, and no depth in a
  // band of columns across the edge between them.
  const DepthImage depth = ray_depth_map(cam.intrinsics(), kW, kH, [](std::uint32_t x, std::uint32_t) {
    return x >= 26 && x < 38 ? 0.0 : (x < 32 ? 2.0 : 6.0);
  });
  const Expected<Relief> r = build_relief(cam, {}, {}, {}, &depth);
  ASSERT_TRUE(r) << r.error().message();
  const TriangleMesh m = relief_mesh(*r);
  ASSERT_EQ(m.vertex_count(), kW * kH);
  std::uint32_t near = 0, far = 0;
  for (std::uint32_t v = 0; v < m.vertex_count(); ++v) {
    const double z = m.position(v).z();
    EXPECT_TRUE(std::abs(z - 2) < 0.02 || std::abs(z - 6) < 0.06) << "vertex " << v << " at z " << z;
    (z < 4 ? near : far) += 1;
  }
  EXPECT_GE(near, 26u * kH);
  EXPECT_GE(far, 26u * kH);
  // The hole takes the background: beside the background it is far, and each row steps
  // once from near to far (one wall, no slope).
  for (std::uint32_t y = 0; y < kH; ++y) {
    EXPECT_NEAR(r->depth[r->index(37, y)], 6.0, 0.06);
    int steps = 0;
    for (std::uint32_t x = 0; x + 1 < kW; ++x)
      steps += (r->depth[r->index(x, y)] < 4) != (r->depth[r->index(x + 1, y)] < 4);
    EXPECT_EQ(steps, 1) << "row " << y;
  }
}

TEST(Relief, MeshDepthWinsOverTheDepthMap) {
  const ViewCamera cam = identity_camera();
  const TriangleMesh mesh = left_half_plane(cam, 2);
  // The depth map puts everything in front of the mesh.
  const DepthImage depth = ray_depth_map(cam.intrinsics(), kW, kH, [](auto, auto) { return 1.0; });
  const Expected<Relief> r = build_relief(cam, mesh.positions, mesh.faces, all_faces(mesh), &depth);
  ASSERT_TRUE(r) << r.error().message();
  for (std::uint32_t y = 0; y < kH; ++y) {
    for (std::uint32_t x = 0; x < 32; ++x) {
      EXPECT_EQ(r->source[r->index(x, y)], ReliefSource::kMesh);
      EXPECT_NEAR(r->depth[r->index(x, y)], 2 + r->offset, 1e-5);
    }
    // The column beside the mesh stays behind it (the silhouette rule); farther ones keep the
    // depth map's depth.
    EXPECT_NEAR(r->depth[r->index(32, y)], 2 + r->offset, 1e-5);
    for (std::uint32_t x = 33; x < kW; ++x) EXPECT_NEAR(r->depth[r->index(x, y)], 1.0, 1e-5);
  }
}

// The first hit of the segment p0 -> p1 on any face of `m` (segment parameter), or +inf.
double first_hit_brute_force(const TriangleMesh& m, const Vec3f& p0, const Vec3f& p1) {
  const SegmentQuery q = make_segment_query(p0, p1);
  double best = std::numeric_limits<double>::infinity();
  for (std::uint32_t f = 0; f < m.face_count(); ++f) {
    SegmentHit hit;
    if (intersect_segment_triangle(q, m.position(m.faces[3 * f]), m.position(m.faces[3 * f + 1]),
                                   m.position(m.faces[3 * f + 2]), hit))
      best = std::min(best, hit.t);
  }
  return best;
}

TEST(Relief, StaysBehindTheMeshAtItsSilhouette) {
  // The mesh's edge falls inside a grid cell (between pixel centres 31.5 and 32.5), and the
  // depth map puts the rest in front of the mesh: without the silhouette rule the relief
  // triangles of that cell would rise in front of the mesh's last sliver.
  const ViewCamera cam = identity_camera();
  const TriangleMesh mesh = left_half_plane(cam, 2);
  const DepthImage depth = ray_depth_map(cam.intrinsics(), kW, kH, [](auto, auto) { return 1.0; });
  const Expected<Relief> r = build_relief(cam, mesh.positions, mesh.faces, all_faces(mesh), &depth);
  ASSERT_TRUE(r) << r.error().message();
  const TriangleMesh relief = relief_mesh(*r);
  int on_mesh = 0;
  for (double v = 10.25; v < 40; v += 7.5)
    for (double u = 28; u < 32; u += 0.05) {
      const Vec3f p1 = cam.camera_from_ideal_pixel({u, v}, 10).cast<float>();
      const double t_mesh = first_hit_brute_force(mesh, Vec3f::Zero(), p1);
      if (!std::isfinite(t_mesh)) continue;
      ++on_mesh;
      EXPECT_GT(first_hit_brute_force(relief, Vec3f::Zero(), p1), t_mesh) << "pixel " << u << "," << v;
    }
  EXPECT_GT(on_mesh, 200);
}

TEST(Relief, LiesBehindTheMeshByHalfAnEdge) {
  const ViewCamera cam = identity_camera();
  // A 10 x 10 grid over 3 x 6 units: edges of 0.3 and 0.6 and diagonals; the median is 0.6.
  const TriangleMesh mesh = left_half_plane(cam, 3);
  const Expected<Relief> r = build_relief(cam, mesh.positions, mesh.faces, all_faces(mesh), nullptr);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_NEAR(r->offset, 0.3, 1e-5);
  const TriangleMesh m = relief_mesh(*r);
  for (std::uint32_t y = 0; y < kH; ++y)
    for (std::uint32_t x = 0; x < kW; ++x) {
      const std::size_t i = r->index(x, y);
      if (r->source[i] != ReliefSource::kMesh) continue;
      EXPECT_NEAR(r->depth[i] - r->mesh_depth[i], r->offset, 1e-5);
      EXPECT_NEAR(m.position(static_cast<std::uint32_t>(i)).z(), 3 + r->offset, 1e-5);
    }
  // Without a depth map the rest is filled from the mesh's relief: the plane continued.
  for (std::size_t i = 0; i < r->depth.size(); ++i) {
    EXPECT_NE(r->source[i], ReliefSource::kNone);
    EXPECT_NEAR(r->depth[i], 3 + r->offset, 1e-5);
  }
}

TEST(Relief, MeshHasAVertexPerPixelAtItsDepthInTheWorld) {
  // A turned and moved camera, a photo twice the depth map's size.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Vec3d(0.3, 1, -0.2).normalized()).toRotationMatrix();
  const ViewCamera cam(small_camera(2 * kW, 2 * kH), R, Vec3d(0.5, -1, 2));
  const TriangleMesh mesh = left_half_plane(cam, 2.5);
  const DepthImage depth = ray_depth_map(cam.intrinsics(), kW, kH,
                                         [](std::uint32_t x, std::uint32_t y) { return 4.0 + 0.01 * x + 0.02 * y; });
  const Expected<Relief> r = build_relief(cam, mesh.positions, mesh.faces, all_faces(mesh), &depth);
  ASSERT_TRUE(r) << r.error().message();
  ASSERT_EQ(r->width, kW);
  EXPECT_DOUBLE_EQ(r->camera.intrinsics().fx, cam.intrinsics().fx / 2);
  EXPECT_DOUBLE_EQ(r->camera.intrinsics().cy, cam.intrinsics().cy / 2);
  const TriangleMesh m = relief_mesh(*r);
  ASSERT_EQ(m.vertex_count(), kW * kH);
  ASSERT_EQ(m.face_count(), 2 * (kW - 1) * (kH - 1));
  for (std::uint32_t y = 0; y < kH; ++y)
    for (std::uint32_t x = 0; x < kW; ++x) {
      const std::size_t i = r->index(x, y);
      const Vec3d c = cam.camera_from_world(m.position(static_cast<std::uint32_t>(i)).cast<double>());
      EXPECT_NEAR(c.z(), r->depth[i], 1e-4);
      // On the ray through the grid pixel's centre: photo pixel 2 (x + 0.5).
      const Eigen::Vector2d px = cam.ideal_pixel_from_camera(c);
      EXPECT_NEAR(px.x(), 2 * (x + 0.5), 1e-3);
      EXPECT_NEAR(px.y(), 2 * (y + 0.5), 1e-3);
    }
  // Every triangle faces the camera.
  const Vec3d eye = cam.center();
  for (std::uint32_t f = 0; f < m.face_count(); ++f) {
    const Vec3d a = m.position(m.faces[3 * f]).cast<double>(), b = m.position(m.faces[3 * f + 1]).cast<double>(),
                c = m.position(m.faces[3 * f + 2]).cast<double>();
    ASSERT_LT((b - a).cross(c - a).dot(a - eye), 0) << "face " << f;
  }
}

TEST(Relief, SplitsEachCellAlongTheShorterDiagonal) {
  const ViewCamera cam = identity_camera(small_camera(4, 3));
  DepthImage depth{4, 3, std::vector<float>(12, 0), false};  // z-depth, as COLMAP writes it
  // Pixel (1, 1) far back: the diagonals through it are the long ones in cells touching it.
  for (std::size_t i = 0; i < 12; ++i) depth.values[i] = i == 5 ? 9.0f : 2.0f;
  const Expected<Relief> r = build_relief(cam, {}, {}, {}, &depth);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_FLOAT_EQ(r->depth[5], 9.0f);
  const TriangleMesh m = relief_mesh(*r);
  ASSERT_EQ(m.face_count(), 12u);
  for (std::uint32_t f = 0; f < m.face_count(); ++f) {
    // A face using vertex 5 uses it as a corner, never as the end of a diagonal.
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t a = m.faces[3 * f + c], b = m.faces[3 * f + (c + 1) % 3];
      const int dx = static_cast<int>(a % 4) - static_cast<int>(b % 4),
                dy = static_cast<int>(a / 4) - static_cast<int>(b / 4);
      if (dx != 0 && dy != 0) {
        EXPECT_TRUE(a != 5 && b != 5) << "diagonal " << a << "-" << b;
      }
    }
  }
}

TEST(Relief, RasterizesSharedEdgesThroughPixelCentresOnce) {
  // A quad whose diagonal and sides run through pixel centres: the two triangles cover every
  // pixel centre inside, and the fill rule gives the centres on the diagonal to one of them.
  const ViewCamera cam = identity_camera();
  TriangleMesh m;
  // At z = 1, pixel centre (u, v) is x = (u - 32) / 50. Corners at centres (10.5, 10.5) and (30.5, 30.5).
  auto at = [](double u, double v) { return Vec3d((u - 32) / 50, (v - 24) / 50, 1); };
  for (const Vec3d& p : {at(10.5, 10.5), at(30.5, 10.5), at(10.5, 30.5), at(30.5, 30.5)})
    for (int c = 0; c < 3; ++c) m.positions.push_back(static_cast<float>(p[c]));
  m.faces = {0, 2, 1, 1, 2, 3};
  const Expected<Relief> r = build_relief(cam, m.positions, m.faces, all_faces(m), nullptr);
  ASSERT_TRUE(r) << r.error().message();
  std::uint32_t covered = 0;
  for (std::uint32_t y = 0; y < kH; ++y)
    for (std::uint32_t x = 0; x < kW; ++x)
      if (r->mesh_depth[r->index(x, y)] > 0) {
        ++covered;
        EXPECT_TRUE(x >= 10 && x <= 30 && y >= 10 && y <= 30) << x << "," << y;
      }
  // Interior centres (19 x 19) and, of the boundary, the top-left rule's share; never less.
  EXPECT_GE(covered, 19u * 19u);
  EXPECT_LE(covered, 21u * 21u);
}

TEST(Relief, BackdropBehindWhatHasNoDepth) {
  const ViewCamera cam = identity_camera();
  // Depth only in an 8 x 8 patch in a corner; the far corner is out of the fill's reach.
  const DepthImage depth = ray_depth_map(cam.intrinsics(), kW, kH,
                                         [](std::uint32_t x, std::uint32_t y) { return x < 8 && y < 8 ? 3.0 : 0.0; });
  const Expected<Relief> r = build_relief(cam, {}, {}, {}, &depth);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_NEAR(r->backdrop_depth, 4.5, 1e-4);
  EXPECT_EQ(r->source[r->index(kW - 1, kH - 1)], ReliefSource::kBackdrop);
  EXPECT_NEAR(r->depth[r->index(kW - 1, kH - 1)], 4.5, 1e-4);
  EXPECT_EQ(r->source[r->index(10, 10)], ReliefSource::kFill);
  EXPECT_NEAR(r->depth[r->index(10, 10)], 3.0, 1e-4);
  EXPECT_EQ(std::count(r->source.begin(), r->source.end(), ReliefSource::kNone), 0);
}

TEST(Relief, TurnsTheDepthMapAndChecksItsAspect) {
  const ViewCamera cam = identity_camera();
  // Stored portrait (48 x 64), z-depths: one clockwise turn shows it as the 64 x 48 photo.
  // Stored pixel (x, y) lands on (63 - y, x): a depth that grows with stored y grows to the left.
  DepthImage raw{kH, kW, std::vector<float>(std::size_t{kW} * kH), false};
  for (std::uint32_t y = 0; y < kW; ++y)
    for (std::uint32_t x = 0; x < kH; ++x) raw.values[std::size_t{y} * kH + x] = 2.0f + static_cast<float>(y);
  ReliefOptions turned;
  turned.depth_map_turns = 1;
  const Expected<Relief> r = build_relief(cam, {}, {}, {}, &raw, turned);
  ASSERT_TRUE(r) << r.error().message();
  ASSERT_EQ(r->width, kW);
  EXPECT_FLOAT_EQ(r->depth[r->index(kW - 1, 5)], 2.0f);
  EXPECT_FLOAT_EQ(r->depth[r->index(0, 5)], 2.0f + 63);
  const Expected<Relief> wrong = build_relief(cam, {}, {}, {}, &raw);
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().reason.find("aspect"), std::string::npos) << wrong.error().message();
}

TEST(Relief, RefusesWhatItCannotBuild) {
  const ViewCamera cam = identity_camera();
  EXPECT_FALSE(build_relief(ViewCamera{}, {}, {}, {}, nullptr));
  EXPECT_FALSE(build_relief(cam, {}, {}, {}, nullptr));  // nothing to take a depth from
  const TriangleMesh mesh = left_half_plane(cam, 2);
  const std::vector<FaceId> missing = {mesh.face_count()};
  EXPECT_FALSE(build_relief(cam, mesh.positions, mesh.faces, missing, nullptr));
  // A default grid without depth map: the longer side is 504 pixels.
  const ViewCamera big = identity_camera(small_camera(2016, 1512));
  const TriangleMesh big_mesh = left_half_plane(big, 2);
  const Expected<Relief> r = build_relief(big, big_mesh.positions, big_mesh.faces, all_faces(big_mesh), nullptr);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->width, 504u);
  EXPECT_EQ(r->height, 378u);
}

// --- The shared monstree scene -------------------------------------------------------------

std::string monstree() { return (test::shared_data() / "monstree").string(); }

// The depth map read here on its own (not with io/mvei.h): header, then floats; turned like
// the view (stored (x, y) to (H - 1 - y, x) per clockwise turn). Empty when unreadable.
struct TestDepth {
  std::uint32_t w = 0, h = 0;
  std::vector<float> d;
};
TestDepth read_depth_independently(const std::string& path, int turns) {
  TestDepth out;
  const std::string bytes = test::read_text_file(path);
  if (bytes.size() < 27 || bytes.compare(0, 11, std::string("\x89MVE_IMAGE\n", 11)) != 0) return out;
  std::int32_t head[4];
  std::memcpy(head, bytes.data() + 11, sizeof head);
  if (head[2] != 1 || head[3] != 9 || bytes.size() != 27 + 4ull * head[0] * head[1]) return out;
  out.w = static_cast<std::uint32_t>(head[0]), out.h = static_cast<std::uint32_t>(head[1]);
  out.d.resize(std::size_t{out.w} * out.h);
  std::memcpy(out.d.data(), bytes.data() + 27, out.d.size() * 4);
  for (int t = 0; t < turns; ++t) {
    TestDepth r{out.h, out.w, std::vector<float>(out.d.size())};
    for (std::uint32_t y = 0; y < out.h; ++y)
      for (std::uint32_t x = 0; x < out.w; ++x)
        r.d[std::size_t{x} * r.w + (out.h - 1 - y)] = out.d[std::size_t{y} * out.w + x];
    out = std::move(r);
  }
  return out;
}

// The first hit of a segment on a mesh, through a grid over it: the segment parameter, or
// +inf. Both sides of each face count.
struct RayCaster {
  const TriangleMesh* mesh = nullptr;
  UniformGrid grid;

  explicit RayCaster(const TriangleMesh& m) : mesh(&m), grid(build_uniform_grid(m.positions, m.faces, {})) {}
  double first_hit(const Vec3f& p0, const Vec3f& p1) const {
    const SegmentQuery q = make_segment_query(p0, p1);
    double best = std::numeric_limits<double>::infinity();
    grid.walk_segment(p0, p1, [&](const GridLeaf&, std::span<const FaceId> faces, float, float t_exit) {
      for (const FaceId f : faces) {
        SegmentHit hit;
        if (intersect_segment_triangle(q, mesh->position(mesh->faces[3 * f]), mesh->position(mesh->faces[3 * f + 1]),
                                       mesh->position(mesh->faces[3 * f + 2]), hit) &&
            hit.t < best)
          best = hit.t;
      }
      return !(best <= t_exit);
    });
    return best;
  }
};

TEST(SharedRelief, EveryViewIsTangibleWithDepthWhereItShouldBe) {
  TANGIBLE_REQUIRE_SHARED("monstree/views/view_0000.mve/depth-L2.mvei");
  Expected<Scene> scene = load_scene(monstree());
  ASSERT_TRUE(scene) << scene.error().message();
  Expected<TriangleMesh> mesh = read_ply(scene->mesh_path);
  ASSERT_TRUE(mesh) << mesh.error().message();
  const UniformGrid grid = build_uniform_grid(mesh->positions, mesh->faces, GridBuildOptions{});
  const RayCaster mesh_rays(*mesh);

  std::printf("[ relief   ] view | mesh alone | with relief | strikes: mesh, relief | build ms (%s)\n",
              "grid: the depth map's 504x378");
  std::uint32_t mesh_strikes = 0, mesh_wrong = 0, depth_strikes = 0, depth_wrong = 0;
  double full_ms = 0;
  std::string full_size;
  for (const View& view : scene->views) {
    ASSERT_TRUE(view.registered);
    char folder[32];
    std::snprintf(folder, sizeof folder, "view_%04u.mve", view.id);
    const std::string view_folder = monstree() + "/views/" + folder;
    const Expected<DepthImage> depth = read_mvei_depth(depth_map_path(view_folder));
    ASSERT_TRUE(depth) << depth.error().message();
    Expected<ViewSetup> setup = setup_view(view, mesh->positions, mesh->faces, grid);
    ASSERT_TRUE(setup) << setup.error().message();
    ReliefOptions options;
    options.depth_map_turns = view.upright_turns;
    const ViewCamera cam = ViewCamera::of_photo(view);
    const auto t0 = std::chrono::steady_clock::now();
    const Expected<Relief> relief = build_relief(cam, mesh->positions, mesh->faces, setup->faces, &*depth, options);
    const double build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(relief) << relief.error().message();
    const TriangleMesh surface = relief_mesh(*relief);
    // Every relief face looks at the camera: the oracle's first front crossing is its first hit.
    const PopThroughOracle relief_rays(surface.positions, surface.faces);

    // Strikes from the camera through every 8th pixel centre of the 504 x 378 grid (every
    // 32nd pixel of the 2016 x 1512 photo), the grid camera computed here from the photo's.
    const TestDepth td = read_depth_independently(view_folder + "/depth-L2.mvei", view.upright_turns);
    ASSERT_EQ(td.w, relief->width);
    ASSERT_EQ(td.h, relief->height);
    const Intrinsics& k = cam.intrinsics();
    const double sx = static_cast<double>(td.w) / k.width, sy = static_cast<double>(td.h) / k.height;
    const Vec3d eye = cam.center();
    const double reach = 4 * relief->backdrop_depth + 100;
    auto ray_end = [&](int x, int y) {
      const Vec3d dir((x + 0.5 - k.cx * sx) / (k.fx * sx), (y + 0.5 - k.cy * sy) / (k.fy * sy), 1);
      return Vec3d(eye + cam.camera_R_world().transpose() * dir * reach);
    };
    std::uint32_t strikes = 0, hit_mesh = 0, hit_any = 0;
    for (std::uint32_t y = 4; y < td.h; y += 8)
      for (std::uint32_t x = 4; x < td.w; x += 8) {
        ++strikes;
        const Vec3d end = ray_end(static_cast<int>(x), static_cast<int>(y));
        const Vec3f p0 = eye.cast<float>(), p1 = end.cast<float>();
        double t_relief = std::numeric_limits<double>::infinity();
        if (relief_rays.first_front_crossing(p0, p1, &t_relief) == kInvalidId)
          t_relief = std::numeric_limits<double>::infinity();
        const double t_mesh = mesh_rays.first_hit(p0, p1);
        const double t = std::min(t_mesh, t_relief);
        hit_mesh += std::isfinite(t_mesh) ? 1 : 0;
        hit_any += std::isfinite(t) ? 1 : 0;
        if (std::isfinite(t_mesh)) {
          // The mesh is what is touched: nothing of the relief in front of it.
          ++mesh_strikes;
          if (t_relief < t_mesh) {
            ++mesh_wrong;
            ADD_FAILURE() << view.name << " pixel " << x << "," << y << ": relief at " << t_relief * reach
                          << " in front of the mesh at " << t_mesh * reach;
          }
          continue;
        }
        const float d = td.d[std::size_t{y} * td.w + x];
        if (!(d > 0)) continue;
        // Beside the mesh's silhouette the relief is kept behind the mesh: not judged here.
        bool beside_mesh = false;
        for (int dy = -1; dy <= 1 && !beside_mesh; ++dy)
          for (int dx = -1; dx <= 1 && !beside_mesh; ++dx)
            beside_mesh = std::isfinite(
                mesh_rays.first_hit(p0, ray_end(static_cast<int>(x) + dx, static_cast<int>(y) + dy).cast<float>()));
        if (beside_mesh) continue;
        ++depth_strikes;
        const double distance = t * (end - eye).norm();  // dmrecon: distance along the ray
        if (!(std::abs(distance - d) <= 0.02 * d)) {
          ++depth_wrong;
          ADD_FAILURE() << view.name << " pixel " << x << "," << y << ": contact at " << distance
                        << " along the ray, depth map " << d;
        }
      }
    if (view.id == 0) {
      ReliefOptions full = options;
      full.grid_width = k.width, full.grid_height = k.height;
      const auto f0 = std::chrono::steady_clock::now();
      const Expected<Relief> big = build_relief(cam, mesh->positions, mesh->faces, setup->faces, &*depth, full);
      full_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - f0).count();
      ASSERT_TRUE(big) << big.error().message();
      EXPECT_GE(relief_tangible_fraction(*big), 0.99);
      full_size = std::to_string(big->width) + "x" + std::to_string(big->height);
    }
    const double mesh_fraction = mesh_tangible_fraction(*relief), relief_fraction = relief_tangible_fraction(*relief);
    std::printf("[ relief   ] %s (view %2u) | %5.1f %% | %5.1f %% | %5.1f %%, %5.1f %% | %6.1f\n", view.name.c_str(),
                view.id, 100 * mesh_fraction, 100 * relief_fraction, 100.0 * hit_mesh / strikes,
                100.0 * hit_any / strikes, build_ms);
    EXPECT_GE(relief_fraction, 0.99) << view.name;
    EXPECT_GE(static_cast<double>(hit_any), 0.99 * strikes) << view.name;
  }
  std::printf(
      "[ relief   ] strikes on the mesh: %u, relief in front: %u; on the depth map only: %u, off by > 2 %%: %u\n",
      mesh_strikes, mesh_wrong, depth_strikes, depth_wrong);
  std::printf("[ relief   ] view 0 at the photo's full %s: build %.1f ms\n", full_size.c_str(), full_ms);
  EXPECT_GT(mesh_strikes, 10000u);
  EXPECT_GT(depth_strikes, 100u);  // dmrecon's depth where meshclean dropped the surface
}

// The first face of a haptic model that p0 -> p1 meets (either side, or with `front_only` only
// those it enters from the front, as the god-object's first contact), as a segment parameter,
// or +inf; `front` says whether it faces p0. Through the model's own grid.
double first_hit(const HapticModel& model, const Vec3f& p0, const Vec3f& p1, bool* front, bool front_only = false) {
  const SegmentQuery q = make_segment_query(p0, p1);
  const HapticMesh& mesh = model.mesh;
  double best = std::numeric_limits<double>::infinity();
  model.grid.walk_segment(p0, p1, [&](const GridLeaf&, std::span<const FaceId> faces, float, float t_exit) {
    for (const FaceId f : faces) {
      SegmentHit hit;
      if (intersect_segment_triangle(q, mesh.position(mesh.face_vertex(f, 0)), mesh.position(mesh.face_vertex(f, 1)),
                                     mesh.position(mesh.face_vertex(f, 2)), hit) &&
          (hit.front || !front_only) && hit.t < best) {
        best = hit.t;
        *front = hit.front;
      }
    }
    return !(best <= t_exit);
  });
  return best;
}
double first_front_hit(const HapticModel& model, const Vec3f& p0, const Vec3f& p1) {
  bool front = false;
  return first_hit(model, p0, p1, &front, true);
}

// The HIPs of a touch across a row of the relief's grid: from 6 edges in front of the surface
// at pixel x0 pressed to 1.5 edges behind it, slid along the row to x1 that deep below the
// surface (the mesh's depth where the mesh covers a pixel, the relief's elsewhere), slid back
// and drawn out, at `step` world units per tick.
std::vector<Vec3f> touch_across(const Relief& r, std::uint32_t y, std::uint32_t x0, std::uint32_t x1, double edge,
                                double step) {
  const auto surface = [&](double x) {
    const std::size_t i = r.index(static_cast<std::uint32_t>(std::lround(std::clamp(x, 0.0, r.width - 1.0))), y);
    return r.source[i] == ReliefSource::kMesh ? static_cast<double>(r.mesh_depth[i]) : static_cast<double>(r.depth[i]);
  };
  const auto at = [&](double x, double z) -> Vec3f {
    return r.camera.world_from_camera(r.camera.camera_from_ideal_pixel({x + 0.5, y + 0.5}, z)).cast<float>();
  };
  std::vector<Vec3f> corners = {at(x0, surface(x0) - 6 * edge)};
  const int n = 4 * static_cast<int>(std::max(x0, x1) - std::min(x0, x1));
  for (int pass = 0; pass < 2; ++pass)
    for (int k = 0; k <= n; ++k) {
      const double x =
          pass == 0 ? x0 + (static_cast<double>(x1) - x0) * k / n : x1 + (static_cast<double>(x0) - x1) * k / n;
      corners.push_back(at(x, surface(x) + 1.5 * edge));
    }
  corners.push_back(at(x0, surface(x0) - 6 * edge));
  std::vector<Vec3f> hips = {corners.front()};
  for (std::size_t c = 1; c < corners.size(); ++c) {
    const Vec3f from = corners[c - 1], to = corners[c];
    const int steps = std::max(1, static_cast<int>(std::ceil((to - from).norm() / step)));
    for (int k = 1; k <= steps; ++k)
      hips.push_back(from + (to - from) * (static_cast<float>(k) / static_cast<float>(steps)));
  }
  return hips;
}

TEST(SharedRelief, TheViewModelIsTouchedWhereThePhotoShowsIt) {
  TANGIBLE_REQUIRE_SHARED("monstree/views/view_0000.mve/depth-L2.mvei");
  SceneSessionOptions options;
  options.scene.load_points = false;
  options.haptics = HapticsExtent::kView;
  options.relief = ReliefMode::kFill;
  Expected<SceneSession> session = SceneSession::open(monstree(), options);
  ASSERT_TRUE(session) << session.error().message();
  const HapticModel& full = *session->model();
  std::uint32_t mesh_strikes = 0, mesh_wrong = 0, mesh_behind_back = 0, kept_strikes = 0, pressed_strikes = 0,
                depth_wrong = 0;
  std::uint32_t ticks = 0, passes = 0, on_mesh = 0, on_relief = 0;
  for (const std::uint32_t index : {0u, 12u, 20u, 22u}) {
    const View& view = session->scene().views[index];
    Expected<ViewState> state = session->select_view(index);
    ASSERT_TRUE(state) << state.error().message();
    ASSERT_NE(state->relief, nullptr);
    const Relief& relief = *state->relief;
    const HapticModel& model = *state->model;
    const ReliefReach reach = relief_reach(relief, state->setup->workspace);
    char folder[32];
    std::snprintf(folder, sizeof folder, "view_%04u.mve", view.id);
    const TestDepth td =
        read_depth_independently(monstree() + "/views/" + folder + "/depth-L2.mvei", view.upright_turns);
    ASSERT_EQ(td.w, relief.width);
    ASSERT_EQ(td.h, relief.height);

    // Strikes from the camera through every 8th pixel centre of the grid.
    const Vec3d eye = relief.camera.center();
    const auto ray_end = [&](double x, double y) -> Vec3d {
      return relief.camera.world_from_camera(
          relief.camera.camera_from_ideal_pixel({x + 0.5, y + 0.5}, 2 * reach.max_depth));
    };
    std::uint32_t strikes = 0, hits = 0;
    for (std::uint32_t y = 4; y < td.h; y += 8)
      for (std::uint32_t x = 4; x < td.w; x += 8) {
        ++strikes;
        const Vec3d end = ray_end(x, y);
        const Vec3f p0 = eye.cast<float>(), p1 = end.cast<float>();
        const double t = first_front_hit(model, p0, p1);
        hits += std::isfinite(t) ? 1 : 0;
        bool mesh_front = false;
        const double t_mesh = first_hit(full, p0, p1, &mesh_front);
        if (std::isfinite(t_mesh)) {
          // The mesh is what is touched where it faces the camera, at its own depth; where its
          // nearest face is turned away (a thin or flipped part), the relief lies that face's
          // offset behind it.
          ++mesh_strikes;
          const double offset_t = relief.offset / (2 * reach.max_depth);
          const bool right =
              mesh_front ? std::abs(t - t_mesh) <= 1e-6 : t >= t_mesh - 1e-6 && t <= t_mesh + 1.01 * offset_t + 1e-6;
          mesh_behind_back += mesh_front ? 0 : 1;
          if (!right) {
            ++mesh_wrong;
            ADD_FAILURE() << view.name << " pixel " << x << "," << y << ": contact at t " << t << ", the mesh at "
                          << t_mesh << (mesh_front ? "" : " (turned away)");
          }
          continue;
        }
        const float d = td.d[std::size_t{y} * td.w + x];
        if (!(d > 0)) continue;
        bool beside_mesh = false;  // the relief is kept behind the mesh there: not judged
        for (int dy = -1; dy <= 1 && !beside_mesh; ++dy)
          for (int dx = -1; dx <= 1 && !beside_mesh; ++dx)
            beside_mesh = std::isfinite(first_hit(full, p0, ray_end(x + dx, y + dy).cast<float>(), &mesh_front)) ||
                          relief.source[relief.index(x + dx, y + dy)] == ReliefSource::kMesh;
        if (beside_mesh) continue;
        const double distance = t * (end - eye).norm();
        const double ray_per_z = (end - eye).norm() / (2 * reach.max_depth);
        const double z_map = d / ray_per_z, z = distance / ray_per_z;
        if (z_map <= reach.keep_depth) {
          ++kept_strikes;  // within reach: at the depth map's depth
          if (!(std::abs(distance - d) <= 0.02 * d)) {
            ++depth_wrong;
            ADD_FAILURE() << view.name << " pixel " << x << "," << y << ": contact at " << distance << ", depth " << d;
          }
        } else {
          ++pressed_strikes;  // beyond: pressed into the back of the box, behind what is within reach
          if (!(z > reach.keep_depth && z <= reach.max_depth * (1 + 1e-6))) {
            ++depth_wrong;
            ADD_FAILURE() << view.name << " pixel " << x << "," << y << ": contact at z " << z << ", reach "
                          << reach.keep_depth << " - " << reach.max_depth;
          }
        }
      }
    EXPECT_GE(static_cast<double>(hits), 0.99 * strikes) << view.name;

    // Touches across the join, from the mesh onto the relief and back, judged by the oracle.
    const double edge = model.mesh.median_edge_length();
    const PopThroughOracle oracle(model.mesh);
    const std::vector<FaceId>& full_face_of = *state->full_face_of_model_face;
    std::uint32_t view_passes = 0, touches = 0;
    for (std::uint32_t y = 20; y + 20 < relief.height && touches < 6; y += 23)
      for (std::uint32_t x = 10; x + 10 < relief.width && touches < 6; ++x) {
        const bool here = relief.source[relief.index(x, y)] == ReliefSource::kMesh;
        if (!here || relief.source[relief.index(x + 1, y)] == ReliefSource::kMesh) continue;  // mesh, then not
        ++touches;
        for (const double speed : {0.05, 0.5, 5.0}) {
          const std::vector<Vec3f> hips = touch_across(relief, y, x - 8, x + 9, edge, speed * edge);
          GodObject proxy(model.mesh, model.grid);
          proxy.reset(hips.front());
          Vec3f last = proxy.proxy();
          for (std::size_t k = 1; k < hips.size(); ++k) {
            const ContactReport r = proxy.detect(hips[k]);
            ++ticks;
            if (r.contact && r.primitive.kind == PrimitiveKind::kFace)
              ++(full_face_of[r.primitive.id] == kInvalidId ? on_relief : on_mesh);
            const PopThroughCheck c = oracle.check_path(last, hips[k], r.contact, r.proxy);
            if (c.verdict != PopThrough::kNone && view_passes++ == 0)
              ADD_FAILURE() << view.name << " row " << y << " at " << x << ", " << speed << " edges per tick, tick "
                            << k << ": " << to_string(c.verdict) << " face " << c.face;
            last = r.proxy;
          }
        }
      }
    passes += view_passes;
    std::printf("[ relief   ] %s: %u of %u strikes in contact; %u touches across the join; reach %.3f - %.3f\n",
                view.name.c_str(), hits, strikes, touches, reach.keep_depth, reach.max_depth);
  }
  std::printf(
      "[ relief   ] strikes on the mesh: %u (of them on a face turned away: %u; off: %u); on the depth map "
      "only: %u within reach, %u pressed (off: %u)\n",
      mesh_strikes, mesh_behind_back, mesh_wrong, kept_strikes, pressed_strikes, depth_wrong);
  std::printf("[ relief   ] across the join: %u ticks, %u in contact on the mesh, %u on the relief, %u pop-throughs\n",
              ticks, on_mesh, on_relief, passes);
  EXPECT_GT(mesh_strikes, 1000u);
  EXPECT_GT(kept_strikes + pressed_strikes, 50u);
  EXPECT_EQ(passes, 0u);
  EXPECT_GT(on_mesh, ticks / 20);  // both sides of the join are touched
  EXPECT_GT(on_relief, ticks / 20);
}

}  // namespace
}  // namespace tangible

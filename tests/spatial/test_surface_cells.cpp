#include "tangible/spatial/surface_cells.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "tangible/mesh/generate.h"

namespace tangible {
namespace {

Vec3f centroid(const TriangleMesh& m, std::uint32_t f) {
  return (m.position(m.faces[3 * f]) + m.position(m.faces[3 * f + 1]) + m.position(m.faces[3 * f + 2])) / 3.0f;
}

// The cube of p and its centre, computed here from the index's own origin rule (the box of the
// vertices less half a cube) and cell size.
struct Cube {
  std::int64_t x, y, z;
  auto operator<=>(const Cube&) const = default;
};
struct Frame {
  Vec3d origin;
  double size;
  Cube cube_of(const Vec3f& p) const {
    const Vec3d u = (p.cast<double>() - origin) / size;
    return {static_cast<std::int64_t>(std::floor(u.x())), static_cast<std::int64_t>(std::floor(u.y())),
            static_cast<std::int64_t>(std::floor(u.z()))};
  }
  Vec3f centre(const Cube& c) const {
    return (origin + size * Vec3d(static_cast<double>(c.x) + 0.5, static_cast<double>(c.y) + 0.5,
                                  static_cast<double>(c.z) + 0.5))
        .cast<float>();
  }
};
Frame frame_of(const TriangleMesh& m, float size) {
  Vec3d lo = Vec3d::Constant(std::numeric_limits<double>::infinity());
  for (std::uint32_t v = 0; v < m.vertex_count(); ++v) lo = lo.cwiseMin(m.position(v).cast<double>());
  return {lo - Vec3d::Constant(0.5 * static_cast<double>(size)), size};
}

// Every cube that holds a centroid answers with the face whose centroid is nearest its centre
// (brute force), at two sizes: one with a few centroids a cube, and one so fine that every
// face has its own cube (the table grows several times on the way); and on a sphere of 327,680
// faces, where the build's runs of 65,536 faces (four of the icosahedron's faces each) meet
// in cubes that two runs keep, and the whole table must take the nearer of their faces.
TEST(SurfaceCells, EachCubeKeepsTheFaceWhoseCentroidIsNearestItsCentre) {
  const TriangleMesh small = make_noisy_sphere(4, 0.02f, 3), large = make_noisy_sphere(7, 0.02f, 5);
  for (const auto& [m, size] : {std::pair{&small, 0.08f}, std::pair{&small, 0.004f}, std::pair{&large, 0.02f}}) {
    const SurfaceCells cells(m->positions, m->faces, size);
    ASSERT_EQ(cells.cell_size(), size);
    const Frame frame = frame_of(*m, size);
    std::map<Cube, std::pair<float, std::uint32_t>> best;  // cube -> (distance^2, face)
    for (std::uint32_t f = 0; f < m->face_count(); ++f) {
      const Vec3f c = centroid(*m, f);
      const Cube cube = frame.cube_of(c);
      const float d2 = (c - frame.centre(cube)).squaredNorm();
      auto [it, fresh] = best.try_emplace(cube, d2, f);
      if (!fresh && (d2 < it->second.first || (d2 == it->second.first && f < it->second.second))) it->second = {d2, f};
    }
    EXPECT_EQ(cells.cubes(), best.size());
    std::size_t mismatches = 0;
    for (std::uint32_t f = 0; f < m->face_count(); ++f)
      mismatches += cells.face_near(centroid(*m, f)) == best.at(frame.cube_of(centroid(*m, f))).second ? 0 : 1;
    EXPECT_EQ(mismatches, 0u) << "cell size " << size;
    std::printf("[ surface cells ] %u faces, cell %.3f: %zu cubes, %zu bytes\n", m->face_count(), size, cells.cubes(),
                cells.bytes());
  }
}

// The face kept does not depend on the order the faces come in.
TEST(SurfaceCells, TheFaceKeptDoesNotDependOnTheFaceOrder) {
  const TriangleMesh m = make_noisy_sphere(3, 0.02f, 8);
  TriangleMesh reversed = m;
  const std::uint32_t n = m.face_count();
  for (std::uint32_t f = 0; f < n; ++f)
    for (int i = 0; i < 3; ++i) reversed.faces[3 * f + i] = m.faces[3 * (n - 1 - f) + i];
  const SurfaceCells a(m.positions, m.faces, 0.05f), b(reversed.positions, reversed.faces, 0.05f);
  ASSERT_EQ(a.cubes(), b.cubes());
  for (std::uint32_t f = 0; f < n; ++f) {
    const FaceId fa = a.face_near(centroid(m, f)), fb = b.face_near(centroid(m, f));
    ASSERT_NE(fa, kInvalidId);
    EXPECT_EQ(fa, n - 1 - fb) << "face " << f;
  }
}

// The table's bytes (what the cache keeps) are the same whether one thread builds it or all.
TEST(SurfaceCells, TheTableIsTheSameForAnyNumberOfThreads) {
  const TriangleMesh m = make_noisy_sphere(7, 0.02f, 9);
  const SurfaceCells all(m.positions, m.faces, 0.02f);
  const SurfaceCells one = [&] {
    const tbb::global_control only(tbb::global_control::max_allowed_parallelism, 1);
    return SurfaceCells(m.positions, m.faces, 0.02f);
  }();
  ASSERT_EQ(all.bytes(), one.bytes());
  ASSERT_GT(all.cubes(), 0u);
  EXPECT_EQ(0, std::memcmp(all.arrays().slots.data(), one.arrays().slots.data(), all.bytes()));
}

// A batch answers as face_near does point by point: on the surface, off it, outside the box,
// NaN; points past kMaxBatch, and answer slots past the points, get kInvalidId.
TEST(SurfaceCells, FacesNearAnswersAsFaceNearForEachPoint) {
  const TriangleMesh m = make_noisy_sphere(4, 0.02f, 3);
  const SurfaceCells cells(m.positions, m.faces, 0.08f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Vec3f> points = {centroid(m, 0),   Vec3f::Zero(),     centroid(m, 100), Vec3f(5, 0, 0),
                               Vec3f(nan, 0, 0), centroid(m, 2000), centroid(m, 7),   centroid(m, 3000)};
  ASSERT_EQ(points.size(), SurfaceCells::kMaxBatch);
  std::vector<FaceId> faces(points.size() + 2, 12345);
  cells.faces_near(points, faces);
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_EQ(faces[i], cells.face_near(points[i])) << i;
  EXPECT_NE(faces[0], kInvalidId);
  EXPECT_EQ(faces[1], kInvalidId);
  EXPECT_EQ(faces[points.size()], kInvalidId);
  EXPECT_EQ(faces[points.size() + 1], kInvalidId);
  points.push_back(centroid(m, 9));  // one more than a batch holds
  faces.assign(points.size(), 12345);
  cells.faces_near(points, faces);
  EXPECT_EQ(faces.back(), kInvalidId);
  EXPECT_EQ(faces[0], cells.face_near(points[0]));
  const SurfaceCells none;
  none.faces_near(points, faces);
  for (const FaceId f : faces) EXPECT_EQ(f, kInvalidId);
}

// Points away from the surface, outside the box or not finite find nothing; bad sizes and
// broken faces give an empty index, not a crash.
TEST(SurfaceCells, EmptyCubesOutsidePointsAndBadInputFindNothing) {
  const TriangleMesh m = make_noisy_sphere(3, 0.0f, 1);  // radius 1
  const SurfaceCells cells(m.positions, m.faces, 0.05f);
  EXPECT_EQ(cells.face_near(Vec3f::Zero()), kInvalidId);  // the centre of the sphere
  EXPECT_EQ(cells.face_near(Vec3f(5, 0, 0)), kInvalidId);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(cells.face_near(Vec3f(nan, 0, 0)), kInvalidId);
  EXPECT_EQ(cells.face_near(Vec3f(0, -inf, 0)), kInvalidId);
  for (const float bad : {0.0f, -1.0f, nan, inf}) {
    const SurfaceCells none(m.positions, m.faces, bad);
    EXPECT_EQ(none.cubes(), 0u);
    EXPECT_EQ(none.face_near(centroid(m, 0)), kInvalidId);
  }
  std::vector<std::uint32_t> broken = m.faces;
  broken[0] = m.vertex_count() + 7;  // a face that names a vertex that does not exist
  const SurfaceCells skipped(m.positions, broken, 0.05f);
  EXPECT_GT(skipped.cubes(), 0u);
  for (std::uint32_t f = 0; f < m.face_count(); ++f) EXPECT_NE(skipped.face_near(centroid(m, f)), 0u);
  // A point on a flat sheet's plane (the low end of its box), a hair either side of it: the
  // cubes start half a cube below the box, so both find the sheet's cube.
  const std::vector<float> sheet = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const SurfaceCells flat(sheet, std::vector<std::uint32_t>{0, 1, 2}, 0.5f);
  EXPECT_EQ(flat.face_near(Vec3f(0.3f, 0.3f, -1e-7f)), 0u);
  EXPECT_EQ(flat.face_near(Vec3f(0.3f, 0.3f, 1e-7f)), 0u);
  // A box wider than 2^21 cubes on an axis: the size doubles until it fits.
  const std::vector<float> far = {0, 0, 0, 1e6f, 0, 0, 0, 1, 0};
  const SurfaceCells coarse(far, std::vector<std::uint32_t>{0, 1, 2}, 0.01f);
  EXPECT_GT(coarse.cell_size(), 0.01f);
  EXPECT_EQ(coarse.face_near(Vec3f(1e6f / 3, 1.0f / 3, 0)), 0u);
}

}  // namespace
}  // namespace tangible

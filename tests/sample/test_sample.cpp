// The sample scene (issue 7): determinism, the injected defects against tangible's own cleaning
// and topology, the cameras, and the MVE folder read back by load_scene.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <numeric>

#include <gtest/gtest.h>

#include "../support/test_support.h"
#include "tangible/io/mesh_file.h"
#include "tangible/io/mve_scene.h"
#include "tangible/mesh/build_haptic_mesh.h"
#include "tangible/mesh/clean.h"
#include "tangible/prep/haptic_model.h"
#include "tangible/sample/make_sample.h"
#include "tangible/scene/camera.h"
#include "tangible/scene/scene.h"
#include "tangible/scene/walkthrough.h"

namespace tangible {
namespace {

SampleOptions small_options(std::uint64_t seed = 7) {
  SampleOptions o;
  o.triangles = 100'000;
  o.seed = seed;
  return o;
}

const SampleScene& small_sample() {
  static const SampleScene scene = make_sample_scene(small_options());
  return scene;
}

struct Prepared {
  CleanResult clean;
  TopologyReport topology;
  HapticMesh mesh;
};
const Prepared& prepared_sample() {
  static const Prepared p = [] {
    Prepared out;
    out.clean = clean_mesh(small_sample().mesh);
    out.mesh = build_haptic_mesh(out.clean.mesh, &out.topology);
    return out;
  }();
  return p;
}

bool same_bytes(const SampleScene& a, const SampleScene& b) {
  return a.mesh.positions.size() == b.mesh.positions.size() && a.mesh.faces == b.mesh.faces &&
         a.vertex_rgb == b.vertex_rgb &&
         std::memcmp(a.mesh.positions.data(), b.mesh.positions.data(), a.mesh.positions.size() * sizeof(float)) == 0;
}

TEST(SampleScene, SameSeedGivesSameBytes) {
  const SampleScene again = make_sample_scene(small_options());
  EXPECT_TRUE(same_bytes(small_sample(), again));
  ASSERT_EQ(again.views.size(), small_sample().views.size());
  for (std::size_t i = 0; i < again.views.size(); ++i) {
    EXPECT_EQ(again.views[i].camera_R_world, small_sample().views[i].camera_R_world);
    EXPECT_EQ(again.views[i].camera_t_world, small_sample().views[i].camera_t_world);
  }
}

TEST(SampleScene, OtherSeedGivesOtherMesh) {
  const SampleScene other = make_sample_scene(small_options(8));
  EXPECT_FALSE(same_bytes(small_sample(), other));
  EXPECT_EQ(other.truth.seed, 8u);
}

TEST(SampleScene, FaceCountIsNearTheRequest) {
  const SampleScene& s = small_sample();
  EXPECT_EQ(s.mesh.face_count(), s.truth.faces);
  EXPECT_EQ(s.mesh.vertex_count(), s.truth.vertices);
  EXPECT_NEAR(static_cast<double>(s.mesh.face_count()), 100'000.0, 15'000.0);
  EXPECT_EQ(s.vertex_rgb.size(), 3 * std::size_t{s.mesh.vertex_count()});
}

TEST(SampleScene, EveryDefectKindIsPresent) {
  const SampleTruth& t = small_sample().truth;
  EXPECT_GT(t.duplicate_vertices, 100u);
  EXPECT_EQ(t.zero_area_faces, 30u);
  EXPECT_EQ(t.holes, 12u);
  EXPECT_EQ(t.flipped_faces, 20u);
  EXPECT_GT(t.hole_faces_removed, 3 * t.holes);
  EXPECT_EQ(t.dense_levels, 3u);
  // The patch is far denser than the rest: a share of the faces on a small part of the area.
  EXPECT_GT(t.dense_faces, t.faces / 20);
}

// Brute force: positions compared bit for bit (-0 as +0) in an ordered map.
TEST(SampleScene, DuplicateCountMatchesBruteForce) {
  const TriangleMesh& m = small_sample().mesh;
  std::map<std::array<float, 3>, std::uint32_t> seen;
  std::uint32_t duplicates = 0;
  for (std::uint32_t v = 0; v < m.vertex_count(); ++v) {
    std::array<float, 3> p{m.positions[3 * v] + 0.0f, m.positions[3 * v + 1] + 0.0f, m.positions[3 * v + 2] + 0.0f};
    duplicates += seen[p]++ > 0 ? 1u : 0u;
  }
  EXPECT_EQ(duplicates, small_sample().truth.duplicate_vertices);
}

// Brute force: |(b - a) x (c - a)| == 0 in double, as the monstree README counts them.
TEST(SampleScene, ZeroAreaCountMatchesBruteForce) {
  const TriangleMesh& m = small_sample().mesh;
  std::uint32_t zero = 0;
  for (std::uint32_t f = 0; f < m.face_count(); ++f) {
    const Vec3d a = m.position(m.faces[3 * f]).cast<double>(), b = m.position(m.faces[3 * f + 1]).cast<double>(),
                c = m.position(m.faces[3 * f + 2]).cast<double>();
    zero += (b - a).cross(c - a).squaredNorm() == 0 ? 1u : 0u;
  }
  EXPECT_EQ(zero, small_sample().truth.zero_area_faces);
}

TEST(SampleScene, CleaningFindsTheInjectedDefectsExactly) {
  const SampleTruth& t = small_sample().truth;
  const CleanReport& r = prepared_sample().clean.report;
  EXPECT_EQ(r.duplicate_vertices, t.duplicate_vertices);
  EXPECT_EQ(r.faces_removed_zero_area, t.zero_area_faces);
  EXPECT_EQ(r.faces_removed_duplicate_vertices, 0u);
  EXPECT_EQ(r.faces_removed_duplicate, 0u);
  EXPECT_EQ(r.vertices_removed_unreferenced, t.unreferenced_vertices);
  EXPECT_EQ(r.vertices, t.clean_vertices);
  EXPECT_EQ(r.faces, t.clean_faces);
}

TEST(SampleScene, TopologyFindsHolesAndFlipsExactly) {
  const SampleTruth& t = small_sample().truth;
  const TopologyReport& r = prepared_sample().topology;
  EXPECT_EQ(r.boundary_edges, t.boundary_edges);
  EXPECT_EQ(r.inconsistent_orientation_edges, t.inconsistent_edges);
  EXPECT_EQ(r.nonmanifold_edges, 0u);
  EXPECT_EQ(r.components, t.components);
}

// Brute force: boundary edges grouped by shared vertices (union-find) are one loop per hole.
TEST(SampleScene, EachHoleIsOneBoundaryLoop) {
  const HapticMesh& m = prepared_sample().mesh;
  std::vector<std::uint32_t> parent(m.vertex_count());
  std::iota(parent.begin(), parent.end(), 0u);
  const auto root = [&](std::uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  std::vector<bool> on_boundary(m.vertex_count(), false);
  for (EdgeId e = 0; e < m.edge_count(); ++e) {
    if (!(m.edge_flags(e) & kEdgeBoundary)) continue;
    const std::uint32_t a = m.edge_vertex(e, 0), b = m.edge_vertex(e, 1);
    on_boundary[a] = on_boundary[b] = true;
    parent[root(a)] = root(b);
  }
  std::uint32_t loops = 0;
  for (std::uint32_t v = 0; v < m.vertex_count(); ++v) loops += on_boundary[v] && root(v) == v ? 1u : 0u;
  EXPECT_EQ(loops, small_sample().truth.holes);
}

TEST(SampleScene, OrientingFlipsBackExactlyTheFlippedFaces) {
  TriangleMesh mesh = prepared_sample().clean.mesh;
  EXPECT_EQ(orient_consistently(mesh), small_sample().truth.flipped_faces);
  TopologyReport after;
  (void)build_haptic_mesh(mesh, &after);
  EXPECT_EQ(after.inconsistent_orientation_edges, 0u);
}

TEST(SampleScene, PreprocessReportsTheSameCounts) {
  const SampleTruth& t = small_sample().truth;
  PrepOptions options;
  options.orient = true;
  options.max_hole_edges = 0;
  const HapticModel model = preprocess(small_sample().mesh, options);
  EXPECT_EQ(model.report.clean.duplicate_vertices, t.duplicate_vertices);
  EXPECT_EQ(model.report.clean.faces_removed_zero_area, t.zero_area_faces);
  EXPECT_EQ(model.report.topology.faces_flipped, t.flipped_faces);
  EXPECT_EQ(model.report.topology.boundary_edges, t.boundary_edges);
  EXPECT_EQ(model.mesh.face_count(), t.clean_faces);
  EXPECT_EQ(model.report.clean.holes_filled, 0u);
}

// Each hole is the removed 1-ring of a vertex: a loop of its valence, closed again by a fan
// around a new centre, one face per loop edge. The sample has no other boundary.
TEST(SampleScene, PreprocessClosesEveryHole) {
  const SampleTruth& t = small_sample().truth;
  PrepOptions options;
  options.orient = true;
  const HapticModel model = preprocess(small_sample().mesh, options);
  EXPECT_EQ(model.report.clean.holes_filled, t.holes);
  EXPECT_EQ(model.report.clean.faces_added_filling_holes, t.boundary_edges);
  EXPECT_EQ(model.report.clean.vertices_added_filling_holes, t.holes);
  EXPECT_EQ(model.report.topology.boundary_edges, 0u);
  EXPECT_EQ(model.report.topology.nonmanifold_edges, 0u);
  EXPECT_EQ(model.report.topology.inconsistent_orientation_edges, 0u);  // oriented, fills included
  EXPECT_EQ(model.mesh.face_count(), t.clean_faces + t.boundary_edges);
}

TEST(SampleScene, EveryCameraSeesTheWholeObject) {
  const SampleScene& s = small_sample();
  ASSERT_EQ(s.views.size(), 36u);
  for (const View& view : s.views) {
    const ViewCamera camera = ViewCamera::of_photo(view);
    const Vec3d c = camera.camera_from_world(s.object_center);
    ASSERT_GT(c.z(), 0) << view.name;
    const Eigen::Vector2d centre = camera.ideal_pixel_from_camera(c);
    EXPECT_NEAR(centre.x(), 512.0, 1e-6) << view.name;
    EXPECT_NEAR(centre.y(), 384.0, 1e-6) << view.name;
    std::uint32_t outside = 0;
    Eigen::Vector2d lo(1e30, 1e30), hi(-1e30, -1e30);
    for (std::uint32_t v = 0; v < s.mesh.vertex_count(); ++v) {
      const Vec3d q = camera.camera_from_world(s.mesh.position(v).cast<double>());
      const Eigen::Vector2d pixel = camera.ideal_pixel_from_camera(q);
      outside += q.z() > 0 && camera.in_image(pixel) ? 0u : 1u;
      lo = lo.cwiseMin(pixel);
      hi = hi.cwiseMax(pixel);
    }
    EXPECT_EQ(outside, 0u) << view.name;
    const double fill = std::max((hi.x() - lo.x()) / 1024, (hi.y() - lo.y()) / 768);
    EXPECT_GT(fill, 0.4) << view.name << ": the object should fill a good part of the photo";
  }
}

TEST(SampleScene, CamerasAreUprightRotations) {
  for (const View& view : small_sample().views) {
    const Eigen::Matrix3d& R = view.camera_R_world;
    EXPECT_LT((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_NEAR(R.row(0).z(), 0.0, 1e-12) << "image x is horizontal";
    EXPECT_LT(R.row(1).z(), 0.0) << "image y points down the world";
  }
}

TEST(SampleScene, WalkthroughFindsThreeRowsOfTwelveHighestFirst) {
  Scene scene;
  scene.views = small_sample().views;
  const Walkthrough walk = Walkthrough::build(scene);
  ASSERT_EQ(walk.row_count(), 3u);
  for (std::uint32_t r = 0; r < 3; ++r) {
    ASSERT_EQ(walk.rows()[r].size(), 12u);
    for (std::uint32_t k = 0; k < 12; ++k) EXPECT_EQ(scene.views[walk.rows()[r][k]].id, 12 * r + k);
  }
  EXPECT_GT(walk.up().z(), 0.99);
}

Expected<Image> grey_photo(const View& view) { return Image::filled(view.camera.width, view.camera.height, 3, 128); }

SampleOptions writer_options() {
  SampleOptions o;
  o.triangles = 20'000;
  o.seed = 3;
  o.width = 160;
  o.height = 120;
  return o;
}

TEST(MveWriter, FolderReadsBackWithTheSameCamerasAndMesh) {
  const SampleScene s = make_sample_scene(writer_options());
  test::TempDir dir;
  const std::string folder = dir.file("sample");
  ASSERT_TRUE(write_mve_scene(folder, s, grey_photo));
  Expected<Scene> loaded = load_scene(folder);
  ASSERT_TRUE(loaded) << loaded.error().message();
  ASSERT_EQ(loaded->views.size(), 36u);
  EXPECT_EQ(loaded->registered_view_count(), 36u);
  for (std::size_t i = 0; i < 36; ++i) {
    const View& a = s.views[i];
    const View& b = loaded->views[i];
    EXPECT_EQ(b.id, a.id);
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.camera.width, 160u);
    EXPECT_EQ(b.camera.height, 120u);
    EXPECT_NEAR(b.camera.fx, a.camera.fx, 1e-9);
    EXPECT_NEAR(b.camera.fy, a.camera.fy, 1e-9);
    EXPECT_NEAR(b.camera.cx, a.camera.cx, 1e-9);
    EXPECT_NEAR(b.camera.cy, a.camera.cy, 1e-9);
    EXPECT_FALSE(b.camera.has_distortion());
    EXPECT_LT((b.camera_R_world - a.camera_R_world).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((b.camera_t_world - a.camera_t_world).cwiseAbs().maxCoeff(), 1e-9);
  }
  EXPECT_EQ(std::filesystem::path(loaded->mesh_path).filename().string(), kSampleMeshFile);
  Expected<TriangleMesh> mesh = read_mesh(loaded->mesh_path);
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->faces, s.mesh.faces);
  EXPECT_EQ(mesh->positions, s.mesh.positions);
}

TEST(MveWriter, MeshIsBinaryLittleEndianWithColours) {
  const SampleScene s = make_sample_scene(writer_options());
  test::TempDir dir;
  ASSERT_TRUE(write_mve_scene(dir.path().string(), s, grey_photo));
  const std::string text = test::read_text_file(dir.file(kSampleMeshFile));
  const std::size_t end = text.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  const std::string header = text.substr(0, end);
  EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(header.find("property uchar red"), std::string::npos);
  EXPECT_NE(header.find("property list uchar int vertex_indices"), std::string::npos);
  const std::size_t body = text.size() - end - 11;
  EXPECT_EQ(body, 15 * std::size_t{s.mesh.vertex_count()} + 13 * std::size_t{s.mesh.face_count()});
  // The first vertex's colour, after its 12 bytes of position.
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(static_cast<std::uint8_t>(text[end + 11 + 12 + k]), s.vertex_rgb[k]);
}

TEST(MveWriter, MetaIniIsMvesFormatAndParsesBack) {
  const View& view = small_sample().views[5];
  const std::string text = mve_meta_text(view);
  EXPECT_EQ(text.rfind("# MVE view meta data is stored in INI-file syntax.\n", 0), 0u);
  Expected<MveViewMeta> meta = parse_mve_meta(text, "meta.ini");
  ASSERT_TRUE(meta) << meta.error().message();
  EXPECT_EQ(meta->id, 5u);
  EXPECT_EQ(meta->name, view.name);
  EXPECT_DOUBLE_EQ(meta->focal_length, view.camera.fx / 1024.0);
  EXPECT_EQ(meta->pixel_aspect, 1.0);
  EXPECT_EQ(meta->principal_x, 0.5);
  EXPECT_EQ(meta->principal_y, 0.5);
  EXPECT_EQ(meta->k1, 0.0);
  EXPECT_EQ(meta->rotation, view.camera_R_world);  // shortest round-trip text: bit-exact
  EXPECT_EQ(meta->translation, view.camera_t_world);
}

TEST(MveWriter, GroundTruthJsonHasTheCounts) {
  const SampleScene s = make_sample_scene(writer_options());
  test::TempDir dir;
  ASSERT_TRUE(write_mve_scene(dir.path().string(), s, grey_photo));
  const std::string json = test::read_text_file(dir.file(kSampleTruthFile));
  EXPECT_NE(json.find("\"seed\": 3,"), std::string::npos);
  EXPECT_NE(json.find("\"duplicate_vertices\": " + std::to_string(s.truth.duplicate_vertices) + ","),
            std::string::npos);
  EXPECT_NE(json.find("\"flipped_faces\": 20,"), std::string::npos);
  EXPECT_NE(json.find("\"views\": 36,"), std::string::npos);
}

TEST(MveWriter, RenderErrorStopsTheWrite) {
  const SampleScene s = make_sample_scene(writer_options());
  test::TempDir dir;
  const Status status = write_mve_scene(dir.path().string(), s,
                                        [](const View&) -> Expected<Image> { return make_error("no OpenGL context"); });
  ASSERT_FALSE(status);
  EXPECT_EQ(status.error().reason, "no OpenGL context");
  EXPECT_FALSE(std::filesystem::exists(dir.file(kSampleMeshFile)));
}

TEST(MveWriter, PhotoOfTheWrongSizeIsAnError) {
  const SampleScene s = make_sample_scene(writer_options());
  test::TempDir dir;
  const Status status = write_mve_scene(dir.path().string(), s,
                                        [](const View&) -> Expected<Image> { return Image::filled(64, 48, 3, 0); });
  ASSERT_FALSE(status);
  EXPECT_NE(status.error().reason.find("calibrated for 160x120"), std::string::npos) << status.error().message();
}

// Runs write_mve_scene(dir) in a child process that SIGKILLs itself while the fourth photo
// is rendered; returns the child's pid once it is gone, or -1 if it was not killed so.
pid_t killed_writer(const std::string& dir, const SampleScene& s) {
  const pid_t pid = fork();
  if (pid == 0) {
    int photos = 0;
    (void)write_mve_scene(dir, s, [&](const View& view) -> Expected<Image> {
      if (++photos == 4) raise(SIGKILL);
      return grey_photo(view);
    });
    _exit(0);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) != pid || !WIFSIGNALED(status) || WTERMSIG(status) != SIGKILL) return -1;
  return pid;
}

std::size_t photos_under(const std::filesystem::path& dir) {
  std::size_t n = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir, ec))
    n += e.path().filename() == "undistorted.png" ? 1 : 0;
  return n;
}

TEST(MveWriter, KilledWriteLeavesNoFolder) {
  const SampleScene s = make_sample_scene(writer_options());
  test::TempDir dir;
  const std::string folder = dir.file("sample");
  const pid_t child = killed_writer(folder, s);
  ASSERT_GT(child, 0);
  EXPECT_FALSE(std::filesystem::exists(folder));
  EXPECT_FALSE(load_scene(folder).has_value());
  // It was killed midway: three photos are in its temporary folder, beside DIR.
  EXPECT_EQ(photos_under(folder + ".tmp-" + std::to_string(child)), 3u);
}

TEST(MveWriter, KilledRewriteLeavesTheOldSceneWhole) {
  const SampleScene old_scene = make_sample_scene(writer_options());
  SampleOptions other = writer_options();
  other.seed = 4;
  const SampleScene new_scene = make_sample_scene(other);
  test::TempDir dir;
  const std::string folder = dir.file("sample");
  ASSERT_TRUE(write_mve_scene(folder, old_scene, grey_photo));
  const std::string truth = test::read_text_file(folder + "/" + kSampleTruthFile);
  const std::string mesh = test::read_text_file(folder + "/" + kSampleMeshFile);
  ASSERT_GT(killed_writer(folder, new_scene), 0);
  EXPECT_EQ(test::read_text_file(folder + "/" + kSampleTruthFile), truth);
  EXPECT_EQ(test::read_text_file(folder + "/" + kSampleMeshFile), mesh);
  EXPECT_EQ(photos_under(folder), 36u);
  Expected<Scene> loaded = load_scene(folder);
  ASSERT_TRUE(loaded) << loaded.error().message();
  EXPECT_EQ(loaded->views.size(), 36u);
}

TEST(MveWriter, RewriteReplacesTheWholeFolderAndLeavesNoTemporary) {
  SampleOptions fewer = writer_options();
  fewer.views_per_row = 2;
  test::TempDir dir;
  const std::string folder = dir.file("sample");
  ASSERT_TRUE(write_mve_scene(folder, make_sample_scene(writer_options()), grey_photo));
  test::write_text_file(folder + "/stale.txt", "from before");
  ASSERT_TRUE(write_mve_scene(folder, make_sample_scene(fewer), grey_photo));
  EXPECT_FALSE(std::filesystem::exists(folder + "/stale.txt"));
  EXPECT_EQ(photos_under(folder), 6u);  // no views of the larger sample stay behind
  std::size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "sample");
  }
  EXPECT_EQ(entries, 1u);
}

TEST(MveWriter, NextWriteRemovesTheTemporaryOfAKilledRun) {
  const SampleScene s = make_sample_scene(writer_options());
  test::TempDir dir;
  const std::string folder = dir.file("sample");
  const pid_t child = killed_writer(folder, s);
  ASSERT_GT(child, 0);
  ASSERT_TRUE(std::filesystem::exists(folder + ".tmp-" + std::to_string(child)));
  ASSERT_TRUE(write_mve_scene(folder, s, grey_photo));
  EXPECT_FALSE(std::filesystem::exists(folder + ".tmp-" + std::to_string(child)));
  EXPECT_EQ(photos_under(folder), 36u);
}

}  // namespace
}  // namespace tangible

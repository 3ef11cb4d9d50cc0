// The scene session: WorkspaceMap -> DeviceMapping, the view's part of the mesh as its own
// model (Fig. 9b), and on the real MVE scene per-view mappings and models.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <random>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

#include "../support/test_support.h"
#include "scene_fixtures.h"
#include "tangible/collision/ray_triangle.h"
#include "tangible/io/colmap_model.h"
#include "tangible/io/mesh_file.h"
#include "tangible/mesh/clean.h"
#include "tangible/mesh/generate.h"
#include "tangible/prep/cache.h"
#include "tangible/scene/scene_session.h"

namespace tangible {
namespace {

// Relative distance |a - b| / max(|b|, 1): world points of the scene lie around 10 units out.
double relative_error(const Vec3d& a, const Vec3d& b) { return (a - b).norm() / std::max(b.norm(), 1.0); }

// Checks the mapping against the WorkspaceMap it came from on random device points (inside
// and well beyond the box), for positions both ways and for force directions.
void expect_mapping_matches(const DeviceMapping& mapping, const WorkspaceMap& map, std::uint32_t seed) {
  EXPECT_TRUE(mapping.valid());
  EXPECT_NEAR(mapping.mm_per_world_unit, map.mm_per_world_unit(), 1e-6 * map.mm_per_world_unit());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-150, 150);
  for (int i = 0; i < 1000; ++i) {
    const Vec3d p_mm(u(rng), u(rng), u(rng));
    const Vec3d expected = map.world_from_device(p_mm);
    const Vec3d got = mapping.world_from_device(p_mm.cast<float>()).cast<double>();
    ASSERT_LT(relative_error(got, expected), 1e-4) << "device point " << p_mm.transpose();
    const Vec3d back = mapping.device_from_world(expected.cast<float>()).cast<double>();
    ASSERT_LT((back - p_mm).norm(), 1e-4 * std::max(p_mm.norm(), 1.0) * std::max(map.mm_per_world_unit(), 1.0));
    const Vec3d f(u(rng), u(rng), u(rng));
    const Vec3d f_device = mapping.device_force_from_world(f.cast<float>()).cast<double>();
    ASSERT_LT((f_device - map.device_from_world_direction(f)).norm(), 1e-4 * f.norm());
  }
}

TEST(DeviceMappingOf, MatchesTheWorkspaceMapOnRandomPoints) {
  const Intrinsics k = colmap_intrinsics(CameraModel::kPinhole, 640, 480, std::vector<double>{500, 500, 330, 235});
  const ViewCamera camera(k, test::rotation_about({0.4, 1, -0.3}, 0.9), Vec3d(0.2, -0.1, 0.7));
  DeviceBox box;
  box.center_mm = Vec3d(10, -20, 5);  // an off-centre box, so the translation term is exercised
  const WorkspaceMap fit = WorkspaceMap::fit(camera, Vec3d(-2, -1, 9.5), Vec3d(2, 1, 10.5), box);
  expect_mapping_matches(device_mapping_of(fit), fit, 1);
  const WorkspaceMap zoomed = fit.zoomed(3.0, {100, 400});
  expect_mapping_matches(device_mapping_of(zoomed), zoomed, 2);
}

TEST(DeviceMappingOf, DeviceAxesFollowTheImage) {
  // Camera = world: device x is image right (+x), y is image up (-y), z toward the viewer (-z).
  const Intrinsics k = colmap_intrinsics(CameraModel::kPinhole, 640, 480, std::vector<double>{500, 500, 320, 240});
  const WorkspaceMap map =
      WorkspaceMap::fit(ViewCamera(k, Eigen::Matrix3d::Identity(), Vec3d::Zero()), Vec3d(-1, -1, 9), Vec3d(1, 1, 11));
  const DeviceMapping m = device_mapping_of(map);
  EXPECT_LT((m.world_R_device.col(0) - Vec3f(1, 0, 0)).norm(), 1e-6f);
  EXPECT_LT((m.world_R_device.col(1) - Vec3f(0, -1, 0)).norm(), 1e-6f);
  EXPECT_LT((m.world_R_device.col(2) - Vec3f(0, 0, -1)).norm(), 1e-6f);
  EXPECT_LT((m.world_t_device.cast<double>() - map.box_center_camera()).norm(), 1e-6);
}

TEST(HapticsExtent, NamesRoundTrip) {
  for (const HapticsExtent e : {HapticsExtent::kFull, HapticsExtent::kView})
    EXPECT_EQ(parse_haptics_extent(to_string(e)), e);
  EXPECT_FALSE(parse_haptics_extent("frustum").has_value());
}

TEST(SubmodelOfFaces, HoldsExactlyTheGivenFacesAndTheVerticesTheyUse) {
  const HapticModel full = preprocess(make_noisy_sphere(4, 0.02f, 7), PrepOptions{});
  std::vector<FaceId> subset;
  std::mt19937 rng(3);
  for (FaceId f = 0; f < full.mesh.face_count(); ++f)
    if (rng() % 3 == 0) subset.push_back(f);
  std::vector<FaceId> full_face_of;
  const HapticModel sub = submodel_of_faces(full, subset, PrepOptions{}, &full_face_of);
  ASSERT_EQ(sub.mesh.face_count(), subset.size());
  ASSERT_EQ(full_face_of.size(), subset.size());
  std::set<VertexId> used;
  for (const FaceId f : subset)
    for (std::uint32_t c = 0; c < 3; ++c) used.insert(full.mesh.face_vertex(f, c));
  EXPECT_EQ(sub.mesh.vertex_count(), used.size());
  for (FaceId f = 0; f < sub.mesh.face_count(); ++f) {
    for (std::uint32_t c = 0; c < 3; ++c) {
      ASSERT_EQ(sub.mesh.position(sub.mesh.face_vertex(f, c)),
                full.mesh.position(full.mesh.face_vertex(full_face_of[f], c)))
          << "face " << f << " corner " << c;
    }
  }
  EXPECT_GT(sub.grid.arrays().nonempty_cells, 0u);
}

// A two-view MVE scene around a unit sphere, its mesh as surface-clean.ply.
void write_sphere_scene(const std::filesystem::path& root) {
  test::write_mve_view(root, 0, test::mve_meta(0, "front", 0.8, Eigen::Matrix3d::Identity(), Vec3d(0, 0, 4)));
  const Eigen::Matrix3d r = test::rotation_about({0, 1, 0}, 0.6);
  test::write_mve_view(root, 1, test::mve_meta(1, "side", 0.8, r, Vec3d(0, 0, 4)));
  ASSERT_TRUE(write_ply((root / "surface-clean.ply").string(), make_noisy_sphere(3, 0.0f, 1)).ok());
}

TEST(SceneSession, OpensASceneAndMapsEachView) {
  const test::TempDir dir;
  write_sphere_scene(dir.path());
  Expected<SceneSession> s = SceneSession::open(dir.path().string());
  ASSERT_TRUE(s.has_value()) << s.error().message();
  EXPECT_EQ(s->model_path(), (dir.path() / "surface-clean.ply").string());
  EXPECT_EQ(s->model()->mesh.face_count(), make_noisy_sphere(3, 0.0f, 1).face_count());
  for (std::uint32_t view = 0; view < 2; ++view) {
    Expected<ViewState> v = s->select_view(view);
    ASSERT_TRUE(v.has_value()) << v.error().message();
    expect_mapping_matches(v->mapping, v->workspace, 10 + view);
    EXPECT_EQ(v->model.get(), s->model().get());
  }
}

TEST(SceneSession, TakesTheCacheBesideTheMeshUnlessItIsOlder) {
  const test::TempDir dir;
  write_sphere_scene(dir.path());
  const std::filesystem::path mesh = dir.path() / "surface-clean.ply";
  const std::filesystem::path cache = dir.path() / "surface-clean.tgc";
  ASSERT_TRUE(save_cache(cache.string(), preprocess(make_noisy_sphere(3, 0.0f, 1), PrepOptions{})).ok());
  std::filesystem::last_write_time(cache, std::filesystem::last_write_time(mesh) + std::chrono::seconds(1));
  Expected<SceneSession> fresh = SceneSession::open(dir.path().string());
  ASSERT_TRUE(fresh.has_value()) << fresh.error().message();
  EXPECT_EQ(fresh->model_path(), cache.string());
  std::filesystem::last_write_time(cache, std::filesystem::last_write_time(mesh) - std::chrono::seconds(10));
  Expected<SceneSession> stale = SceneSession::open(dir.path().string());
  ASSERT_TRUE(stale.has_value()) << stale.error().message();
  EXPECT_EQ(stale->model_path(), mesh.string());
  EXPECT_TRUE(fresh->warnings().empty());
  // The stale cache is not taken silently: the session says why it preprocessed, and how long.
  ASSERT_EQ(stale->warnings().size(), 1u);
  const std::string& said = stale->warnings()[0];
  EXPECT_NE(
      said.find("the cache " + cache.string() + " is older than the mesh: preprocessed " + mesh.string() + " in "),
      std::string::npos)
      << said;
  EXPECT_NE(said.find(" s (`tangible prep " + mesh.string() + " -o " + cache.string() + "` writes the cache)"),
            std::string::npos)
      << said;
}

TEST(SceneSession, SaysWhenNoCacheIsBesideTheMesh) {
  const test::TempDir dir;
  write_sphere_scene(dir.path());
  Expected<SceneSession> s = SceneSession::open(dir.path().string());
  ASSERT_TRUE(s.has_value()) << s.error().message();
  ASSERT_EQ(s->warnings().size(), 1u);
  const std::string cache = (dir.path() / "surface-clean.tgc").string();
  EXPECT_EQ(s->warnings()[0].find("no cache beside the mesh (" + cache + "): preprocessed "), 0u) << s->warnings()[0];
}

TEST(SceneSession, BrokenCacheBesideTheMeshIsSkippedWithAWarning) {
  const test::TempDir dir;
  write_sphere_scene(dir.path());
  const std::filesystem::path cache = dir.path() / "surface-clean.tgc";
  ASSERT_TRUE(save_cache(cache.string(), preprocess(make_noisy_sphere(3, 0.0f, 1), PrepOptions{})).ok());
  std::filesystem::resize_file(cache, std::filesystem::file_size(cache) / 2);  // truncated: magic intact
  std::filesystem::last_write_time(
      cache, std::filesystem::last_write_time(dir.path() / "surface-clean.ply") + std::chrono::seconds(1));
  Expected<SceneSession> s = SceneSession::open(dir.path().string());
  ASSERT_TRUE(s.has_value()) << s.error().message();
  EXPECT_EQ(s->model_path(), (dir.path() / "surface-clean.ply").string());
  ASSERT_EQ(s->warnings().size(), 1u);
  EXPECT_NE(s->warnings()[0].find("surface-clean.tgc"), std::string::npos) << s->warnings()[0];
  EXPECT_NE(s->warnings()[0].find(": preprocessed "), std::string::npos) << s->warnings()[0];
}

// The real MVE scene, opened once for the whole binary (prepping its 412k faces takes seconds).
std::string monstree() { return (test::shared_data() / "monstree").string(); }

SceneSession& monstree_session() {
  static SceneSession* session = [] {
    SceneSessionOptions options;
    options.scene.load_points = false;
    Expected<SceneSession> s = SceneSession::open(monstree(), options);
    if (!s) {
      ADD_FAILURE() << s.error().message();
      return static_cast<SceneSession*>(nullptr);
    }
    return new SceneSession(std::move(*s));
  }();
  if (session == nullptr) throw std::runtime_error("the monstree scene did not open");
  return *session;
}

ViewState select(SceneSession& session, std::uint32_t view, HapticsExtent extent, double zoom = 1) {
  session.set_haptics(extent);
  Expected<ViewState> state = session.select_view(view, zoom);
  if (!state) throw std::runtime_error(state.error().message());
  return std::move(*state);
}

TEST(SharedSceneSession, OpensTheMeshAndTheWalkthrough) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  SceneSession& s = monstree_session();
  EXPECT_EQ(s.scene().views.size(), 23u);
  const CleanReport& clean = s.model()->report.clean;
  EXPECT_EQ(clean.faces_in, 412332u);
  EXPECT_EQ(clean.faces_removed_duplicate, 9u);  // same three vertices as an earlier face
  EXPECT_GT(clean.holes_filled, 0u);             // the small holes of the reconstruction, closed
  EXPECT_EQ(s.model()->mesh.face_count(), 412332u - 9u + clean.faces_added_filling_holes);
  ASSERT_EQ(s.walkthrough().order().size(), 23u);
  EXPECT_EQ(s.first_view(), s.walkthrough().order().front());
  EXPECT_EQ(s.scene().views[s.first_view()].id, 0u);
}

TEST(SharedSceneSession, MappingMatchesTheViewsWorkspaceMap) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  SceneSession& s = monstree_session();
  const ViewState v = select(s, 5, HapticsExtent::kFull);
  expect_mapping_matches(v.mapping, v.workspace, 5);
  const ViewState z = select(s, 5, HapticsExtent::kFull, 2.0);
  expect_mapping_matches(z.mapping, z.workspace, 6);
  EXPECT_NEAR(z.mapping.mm_per_world_unit, 2.0f * v.mapping.mm_per_world_unit, 1e-5f * z.mapping.mm_per_world_unit);
}

TEST(SharedSceneSession, TwoViewsGiveDifferentMappings) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  SceneSession& s = monstree_session();
  const ViewState a = select(s, 0, HapticsExtent::kFull);
  const ViewState b = select(s, 10, HapticsExtent::kFull);
  // Different camera poses: the device axes point elsewhere in the world.
  EXPECT_GT((a.mapping.world_R_device - b.mapping.world_R_device).norm(), 0.1f);
  EXPECT_GT((a.mapping.world_t_device - b.mapping.world_t_device).norm(), 1e-3f);
}

TEST(SharedSceneSession, BoxCentreMapsIntoTheImageOfEveryView) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  SceneSession& s = monstree_session();
  for (const std::uint32_t view : s.walkthrough().order()) {
    const ViewState v = select(s, view, HapticsExtent::kFull);
    const Vec3d world = v.mapping.world_from_device(v.workspace.device_box().center_mm.cast<float>()).cast<double>();
    const Vec3d cam = v.setup->camera.camera_from_world(world);
    EXPECT_GT(cam.z(), 0) << "view " << view;
    EXPECT_TRUE(v.setup->camera.in_image(v.setup->camera.ideal_pixel_from_camera(cam))) << "view " << view;
  }
}

TEST(SharedSceneSession, ViewModelHoldsOnlyTheViewsFaces) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  SceneSession& s = monstree_session();
  const ViewState v = select(s, 0, HapticsExtent::kView);
  const HapticMesh& full = s.model()->mesh;
  // Reference: the view's faces cut out independently, then cleaned.
  TriangleMesh soup;
  for (const FaceId f : v.setup->faces) {
    for (std::uint32_t c = 0; c < 3; ++c) {
      const Vec3f p = full.position(full.face_vertex(f, c));
      soup.faces.push_back(soup.vertex_count());
      soup.positions.insert(soup.positions.end(), {p.x(), p.y(), p.z()});
    }
  }
  const CleanReport reference = clean_mesh(soup).report;
  EXPECT_EQ(v.model->mesh.face_count(), reference.faces);
  EXPECT_EQ(v.model->mesh.vertex_count(), reference.vertices);
  EXPECT_EQ(v.model->mesh.face_count(), v.setup->faces.size());
  EXPECT_LT(v.model->mesh.face_count(), full.face_count());
  ASSERT_NE(v.full_face_of_model_face, nullptr);
  EXPECT_TRUE(std::equal(v.full_face_of_model_face->begin(), v.full_face_of_model_face->end(), v.setup->faces.begin(),
                         v.setup->faces.end()));
}

TEST(SharedSceneSession, SwitchingBackToAViewReusesItsModel) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  SceneSession& s = monstree_session();
  const ViewState first = select(s, 0, HapticsExtent::kView);
  const ViewState other = select(s, 1, HapticsExtent::kView);
  const ViewState again = select(s, 0, HapticsExtent::kView);
  EXPECT_EQ(first.model.get(), again.model.get());
  EXPECT_NE(first.model.get(), other.model.get());
  EXPECT_EQ(select(s, 0, HapticsExtent::kFull).model.get(), s.model().get());  // full: shared, no copy
}

TEST(SharedSceneSession, PressAlongDeviceZAtTheBoxCentreMeetsTheSurface) {
  // The path of the CLI test: from the box's near face straight in, at its centre.
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  SceneSession& s = monstree_session();
  const ViewState v = select(s, 0, HapticsExtent::kFull);
  const SegmentQuery q =
      make_segment_query(v.mapping.world_from_device(Vec3f(0, 0, 35)), v.mapping.world_from_device(Vec3f(0, 0, -35)));
  const HapticMesh& mesh = v.model->mesh;
  double first = 2;
  for (FaceId f = 0; f < mesh.face_count(); ++f) {
    SegmentHit hit;
    if (intersect_segment_triangle(q, mesh.position(mesh.face_vertex(f, 0)), mesh.position(mesh.face_vertex(f, 1)),
                                   mesh.position(mesh.face_vertex(f, 2)), hit) &&
        hit.t < first)
      first = hit.t;
  }
  ASSERT_LT(first, 1.0) << "the press misses the mesh";
  const double press_z = 35 - 70 * first;
  std::cout << "[ session  ] view 0: surface at device z = " << press_z << " mm\n";
  EXPECT_GT(first, 0.0);

  // The surface at the centre that run --json and the viewer report brackets where the press
  // met it. The points are found once per view (setup_view); a switch only maps them.
  const HapticMesh::Arrays& a = v.model->mesh.arrays();
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Vec3d> points = points_at_image_center(v.setup->camera, a.positions, a.faces, v.setup->faces);
  const auto t1 = std::chrono::steady_clock::now();
  const SurfaceDepthMm surface = surface_depth_at_center(v.workspace, v.setup->center_points);
  const auto t2 = std::chrono::steady_clock::now();
  EXPECT_EQ(points, v.setup->center_points);
  ASSERT_GT(surface.vertices, 100u);
  EXPECT_LE(surface.farthest, surface.median);
  EXPECT_LE(surface.median, surface.nearest);
  EXPECT_GE(press_z, surface.farthest - 1.0);
  EXPECT_LE(press_z, surface.nearest + 1.0);
  std::cout << "[ session  ] view 0: " << surface.vertices << " points at the centre of " << v.setup->faces.size()
            << " faces: found in " << std::chrono::duration<double, std::milli>(t1 - t0).count() << " ms, mapped in "
            << std::chrono::duration<double, std::milli>(t2 - t1).count() << " ms\n";
}

TEST(SharedSceneSession, BadViewOrZoomIsAnError) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  SceneSession& s = monstree_session();
  s.set_haptics(HapticsExtent::kFull);
  const Expected<ViewState> missing = s.select_view(23);
  ASSERT_FALSE(missing.has_value());
  EXPECT_NE(missing.error().message().find("no view with index 23"), std::string::npos) << missing.error().message();
  EXPECT_FALSE(s.select_view(0, 0.0).has_value());
  EXPECT_FALSE(s.select_view(0, -1.0).has_value());
}

}  // namespace
}  // namespace tangible

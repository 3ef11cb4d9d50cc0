// The relief a view is touched with (scene/view_relief.h): pressed into the device's reach,
// added to the view's model by SceneSession, and built ahead by ViewPrefetcher.
#include "tangible/scene/view_relief.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numeric>
#include <optional>
#include <stdexcept>

#include <gtest/gtest.h>

#include "../support/same_arrays.h"
#include "../support/test_support.h"
#include "scene_fixtures.h"
#include "tangible/io/mesh_file.h"
#include "tangible/mesh/generate.h"
#include "tangible/scene/scene_session.h"
#include "tangible/scene/view_prefetcher.h"

namespace tangible {
namespace {

// A 64 x 48 pinhole camera at the origin looking along +z (world = camera frame).
ViewCamera small_camera() {
  Intrinsics k;
  k.width = 64, k.height = 48;
  k.fx = k.fy = 50;
  k.cx = 32, k.cy = 24;
  return {k, Eigen::Matrix3d::Identity(), Vec3d::Zero()};
}

// The plane z = depth over the left half of the image (x < 0), front toward the camera.
TriangleMesh left_half_plane(double depth) {
  TriangleMesh m;
  const int n = 8;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      m.positions.insert(m.positions.end(), {static_cast<float>(-3 + 2.99 * i / n),
                                             static_cast<float>(-3 + 6.0 * j / n), static_cast<float>(depth)});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = static_cast<std::uint32_t>(j * (n + 1) + i), b = a + 1, c = a + n + 1, d = c + 1;
      m.faces.insert(m.faces.end(), {a, c, b, b, c, d});
    }
  return m;
}

// A depth map (ray distances, as dmrecon stores them) whose z grows from 2.5 at the middle
// column to 1000 at the right.
DepthImage far_ramp(const ViewCamera& cam) {
  const Intrinsics& k = cam.intrinsics();
  DepthImage d{static_cast<std::uint32_t>(k.width), static_cast<std::uint32_t>(k.height),
               std::vector<float>(static_cast<std::size_t>(k.width * k.height)), true};
  for (std::uint32_t y = 0; y < d.height; ++y)
    for (std::uint32_t x = 0; x < d.width; ++x) {
      const double z = 2.5 * std::pow(400.0, std::max(0.0, (x - d.width / 2.0) / (d.width / 2.0 - 1)));
      const double rx = (x + 0.5 - k.cx) / k.fx, ry = (y + 0.5 - k.cy) / k.fy;
      d.values[std::size_t{y} * d.width + x] = static_cast<float>(z * std::sqrt(rx * rx + ry * ry + 1));
    }
  return d;
}

// The relief of the half plane at z = 2 over the ramp behind it.
Relief ramp_relief() {
  const ViewCamera cam = small_camera();
  const TriangleMesh mesh = left_half_plane(2);
  std::vector<FaceId> faces(mesh.face_count());
  std::iota(faces.begin(), faces.end(), 0u);
  const DepthImage depth = far_ramp(cam);
  Expected<Relief> relief = build_relief(cam, mesh.positions, mesh.faces, faces, &depth);
  if (!relief) throw std::runtime_error(relief.error().message());
  return std::move(*relief);
}

TEST(ReliefMode, NamesRoundTrip) {
  for (const ReliefMode m : {ReliefMode::kOff, ReliefMode::kDepth, ReliefMode::kFill})
    EXPECT_EQ(parse_relief_mode(to_string(m)), m);
  EXPECT_FALSE(parse_relief_mode("on").has_value());
}

TEST(PressIntoReach, KeepsWhatIsWithinReachAndPressesTheRestIntoTheBack) {
  const Relief built = ramp_relief();
  Relief pressed = built;
  const ReliefReach reach{3.0, 4.0};
  press_into_reach(pressed, reach);
  std::uint32_t kept = 0, moved = 0;
  for (std::uint32_t y = 0; y < pressed.height; ++y) {
    float previous = 0;
    for (std::uint32_t x = 0; x < pressed.width; ++x) {
      const std::size_t i = pressed.index(x, y);
      const double before = built.depth[i], after = pressed.depth[i];
      if (built.source[i] == ReliefSource::kMesh || before <= reach.keep_depth) {
        EXPECT_EQ(after, before) << x << "," << y;
        ++kept;
      } else {
        EXPECT_GT(after, reach.keep_depth) << x << "," << y;
        EXPECT_LE(after, reach.max_depth) << x << "," << y;
        // Linear in inverse depth: 1/z' = 1/max + (1/keep - 1/max) keep / z.
        EXPECT_NEAR(1 / after, 0.25 + (1.0 / 3 - 0.25) * 3 / before, 1e-6);
        ++moved;
      }
      if (built.source[i] != ReliefSource::kMesh) {
        EXPECT_GE(pressed.depth[i], previous) << "the order of depths along the ramp is kept at " << x;
        previous = pressed.depth[i];
      }
      // The point stays on its pixel's ray.
      const Eigen::Vector2d pixel = pressed.camera.ideal_pixel_from_camera(pressed.camera_point(x, y));
      EXPECT_NEAR(pixel.x(), x + 0.5, 1e-6);
      EXPECT_NEAR(pixel.y(), y + 0.5, 1e-6);
    }
  }
  EXPECT_GT(kept, pressed.width * pressed.height / 2);
  EXPECT_GT(moved, pressed.width * pressed.height / 4);
}

TEST(ReliefReach, KeepsTheMeshAndPressesIntoTheBackOfTheFittedBox) {
  const ViewCamera cam = small_camera();
  const Relief relief = ramp_relief();
  // A box fitted around the plane: flat, so its depth comes from its width.
  const WorkspaceMap map = WorkspaceMap::fit(cam, Vec3d(-3, -3, 2), Vec3d(0, 3, 2));
  const ReliefReach reach = relief_reach(relief, map);
  const double centre = map.box_center_camera().z(), half = map.box_half_extent_camera().z();
  EXPECT_DOUBLE_EQ(reach.keep_depth, std::max(centre, 2 + relief.offset));
  EXPECT_GE(reach.max_depth, centre + 0.8 * half - 1e-12);
  EXPECT_GE(reach.max_depth, reach.keep_depth + 0.1 * half - 1e-12);
}

// A two-view MVE scene around a unit sphere; view 0 has a dmrecon depth map of a wall at z = 8
// behind it (ray distances), view 1 none.
void write_sphere_scene_with_depth(const std::filesystem::path& root) {
  test::write_mve_view(root, 0, test::mve_meta(0, "front", 0.8, Eigen::Matrix3d::Identity(), Vec3d(0, 0, 4), 0, 0));
  test::write_mve_view(root, 1,
                       test::mve_meta(1, "side", 0.8, test::rotation_about({0, 1, 0}, 0.6), Vec3d(0, 0, 4), 0, 0));
  ASSERT_TRUE(write_ply((root / "surface-clean.ply").string(), make_noisy_sphere(3, 0.0f, 1)).ok());
  const std::uint32_t w = 160, h = 120;  // a quarter of the 640 x 480 photo
  const double f = 0.8 * 160;            // MVE: focal length times the longer side
  std::string mvei("\x89MVE_IMAGE\n", 11);
  for (const std::int32_t v : {static_cast<std::int32_t>(w), static_cast<std::int32_t>(h), 1, 9})
    mvei.append(reinterpret_cast<const char*>(&v), sizeof v);
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) {
      const double rx = (x + 0.5 - w / 2.0) / f, ry = (y + 0.5 - h / 2.0) / f;
      const float d = static_cast<float>(8 * std::sqrt(rx * rx + ry * ry + 1));
      mvei.append(reinterpret_cast<const char*>(&d), sizeof d);
    }
  test::write_text_file((root / "views" / "view_0000.mve" / "depth-L2.mvei").string(), mvei);
}

SceneSession open_session(const std::filesystem::path& root, HapticsExtent haptics, ReliefMode relief) {
  SceneSessionOptions options;
  options.haptics = haptics;
  options.relief = relief;
  Expected<SceneSession> s = SceneSession::open(root.string(), options);
  if (!s) throw std::runtime_error(s.error().message());
  return std::move(*s);
}

TEST(SceneSessionRelief, TheViewModelIsTheViewsFacesAndItsRelief) {
  const test::TempDir dir;
  write_sphere_scene_with_depth(dir.path());
  SceneSession s = open_session(dir.path(), HapticsExtent::kView, ReliefMode::kFill);
  EXPECT_FALSE(s.view_ready(0));
  Expected<ViewState> v = s.select_view(0);
  ASSERT_TRUE(v) << v.error().message();
  EXPECT_TRUE(s.view_ready(0));
  ASSERT_NE(v->relief, nullptr);
  ASSERT_NE(v->relief_mesh, nullptr);
  EXPECT_EQ(v->relief->width, 160u);  // the depth map's grid
  EXPECT_GT(v->relief_faces, v->relief->width * v->relief->height);
  ASSERT_NE(v->full_face_of_model_face, nullptr);
  const std::vector<FaceId>& of = *v->full_face_of_model_face;
  ASSERT_EQ(of.size(), v->model->mesh.face_count());
  // The view's faces first, as they were, then the relief's, which belong to no face of the mesh.
  ASSERT_GE(of.size(), v->setup->faces.size() + v->relief_faces);
  EXPECT_TRUE(std::equal(v->setup->faces.begin(), v->setup->faces.end(), of.begin()));
  EXPECT_EQ(static_cast<std::uint32_t>(std::count(of.begin(), of.end(), kInvalidId)), v->relief_faces);
  const HapticMesh& model = v->model->mesh;
  const HapticMesh& full = s.model()->mesh;
  for (std::size_t f = 0; f < v->setup->faces.size(); ++f)
    for (std::uint32_t c = 0; c < 3; ++c)
      ASSERT_EQ(model.position(model.face_vertex(static_cast<FaceId>(f), c)),
                full.position(full.face_vertex(of[f], c)));

  // Where the sphere does not cover the photo, the wall at z = 8 is pressed into the reach:
  // within it, on its pixel's ray.
  const ReliefReach reach = relief_reach(*v->relief, v->setup->workspace);
  std::uint32_t wall = 0;
  for (std::size_t i = 0; i < v->relief->depth.size(); ++i) {
    if (v->relief->source[i] != ReliefSource::kDepthMap) continue;
    ++wall;
    EXPECT_GT(v->relief->depth[i], reach.keep_depth);
    EXPECT_LE(v->relief->depth[i], reach.max_depth * (1 + 1e-6));
  }
  EXPECT_GT(wall, v->relief->depth.size() / 2);

  // View 1 has no depth map: the mesh and the fill.
  Expected<ViewState> side = s.select_view(1);
  ASSERT_TRUE(side) << side.error().message();
  ASSERT_NE(side->relief, nullptr);
  EXPECT_EQ(std::max(side->relief->width, side->relief->height), kDefaultReliefSide);
  EXPECT_EQ(std::count(side->relief->source.begin(), side->relief->source.end(), ReliefSource::kDepthMap), 0);
  EXPECT_EQ(std::count(side->relief->source.begin(), side->relief->source.end(), ReliefSource::kNone), 0);
}

TEST(SceneSessionRelief, DepthAloneLeavesPixelsWithoutDepthIntangible) {
  const test::TempDir dir;
  write_sphere_scene_with_depth(dir.path());
  SceneSession s = open_session(dir.path(), HapticsExtent::kView, ReliefMode::kDepth);
  Expected<ViewState> side = s.select_view(1);  // no depth map: the relief only behind the mesh
  ASSERT_TRUE(side) << side.error().message();
  ASSERT_NE(side->relief, nullptr);
  EXPECT_GT(std::count(side->relief->source.begin(), side->relief->source.end(), ReliefSource::kNone), 0);
  EXPECT_EQ(std::count(side->relief->source.begin(), side->relief->source.end(), ReliefSource::kFill), 0);
}

TEST(SceneSessionRelief, FullHapticsOrReliefOffKeepTheMeshAlone) {
  const test::TempDir dir;
  write_sphere_scene_with_depth(dir.path());
  SceneSession full = open_session(dir.path(), HapticsExtent::kFull, ReliefMode::kFill);
  Expected<ViewState> v = full.select_view(0);
  ASSERT_TRUE(v) << v.error().message();
  EXPECT_EQ(v->relief, nullptr);
  EXPECT_EQ(v->model.get(), full.model().get());
  SceneSession off = open_session(dir.path(), HapticsExtent::kView, ReliefMode::kOff);
  Expected<ViewState> w = off.select_view(0);
  ASSERT_TRUE(w) << w.error().message();
  EXPECT_EQ(w->relief, nullptr);
  EXPECT_EQ(w->relief_faces, 0u);
  EXPECT_EQ(w->model->mesh.face_count(), w->setup->faces.size());
}

TEST(SceneSessionRelief, ABrokenDepthMapIsAnErrorNamingIt) {
  const test::TempDir dir;
  write_sphere_scene_with_depth(dir.path());
  const std::string path = (dir.path() / "views" / "view_0000.mve" / "depth-L2.mvei").string();
  test::write_text_file(path, std::string("\x89MVE_IMAGE\n", 11) + "short");
  SceneSession s = open_session(dir.path(), HapticsExtent::kView, ReliefMode::kFill);
  Expected<ViewState> v = s.select_view(0);
  ASSERT_FALSE(v);
  EXPECT_NE(v.error().message().find(path), std::string::npos) << v.error().message();
}

TEST(SceneSessionRelief, TheViewModelIsCachedBesideTheSceneAndBuiltAgainWhenStale) {
  namespace fs = std::filesystem;
  const test::TempDir dir;
  write_sphere_scene_with_depth(dir.path());
  const auto select = [&](const DeviceBox& box = {}) {
    SceneSessionOptions options;
    options.haptics = HapticsExtent::kView;
    options.relief = ReliefMode::kFill;
    options.box = box;
    Expected<SceneSession> s = SceneSession::open(dir.path().string(), options);
    if (!s) throw std::runtime_error(s.error().message());
    Expected<ViewState> v = s->select_view(0);
    if (!v) throw std::runtime_error(v.error().message());
    return std::move(*v);
  };
  const ViewState built = select();
  ASSERT_EQ(built.relief_cache.rfind("built and wrote ", 0), 0u) << built.relief_cache;
  const std::string tgc = built.relief_cache.substr(std::string("built and wrote ").size());
  EXPECT_EQ(fs::path(tgc).parent_path(), dir.path() / ".tangible");
  const std::string relief_file = fs::path(tgc).replace_extension(".relief").string();
  ASSERT_TRUE(fs::exists(relief_file));

  // A new session loads it: the same model, face map and relief.
  const ViewState loaded = select();
  EXPECT_EQ(loaded.relief_cache, "loaded " + tgc);
  test::expect_same_mesh_arrays(loaded.model->mesh.arrays(), built.model->mesh.arrays());
  EXPECT_EQ(*loaded.full_face_of_model_face, *built.full_face_of_model_face);
  EXPECT_EQ(loaded.relief_faces, built.relief_faces);
  ASSERT_NE(loaded.relief, nullptr);
  EXPECT_EQ(loaded.relief->depth, built.relief->depth);
  EXPECT_EQ(loaded.relief->source, built.relief->source);
  EXPECT_EQ(loaded.relief->camera.intrinsics().fx, built.relief->camera.intrinsics().fx);
  EXPECT_EQ(loaded.relief_mesh->positions, built.relief_mesh->positions);

  // Another box is another cache.
  DeviceBox other;
  other.size_mm = Vec3d(100, 80, 60);
  EXPECT_EQ(select(other).relief_cache.rfind("built and wrote ", 0), 0u);

  // An input newer than the cache: built again, saying why.
  const fs::path depth = dir.path() / "views" / "view_0000.mve" / "depth-L2.mvei";
  fs::last_write_time(depth, fs::last_write_time(tgc) + std::chrono::seconds(5));
  const ViewState stale = select();
  EXPECT_NE(stale.relief_cache.find("an input's size or time differs"), std::string::npos) << stale.relief_cache;
  EXPECT_NE(stale.relief_cache.find("built and wrote"), std::string::npos) << stale.relief_cache;
  EXPECT_EQ(select().relief_cache, "loaded " + tgc);
  // An input put back with an older time (a copy that keeps times) is noticed too.
  fs::last_write_time(depth, fs::last_write_time(depth) - std::chrono::hours(24));
  const ViewState restored = select();
  EXPECT_NE(restored.relief_cache.find("an input's size or time differs"), std::string::npos) << restored.relief_cache;
  EXPECT_EQ(select().relief_cache, "loaded " + tgc);

  // A damaged or cut .relief is refused with where and why, and written again.
  std::string bytes = test::read_text_file(relief_file);
  for (const auto& [damaged, reason] : std::vector<std::pair<std::string, std::string>>{
           {bytes.substr(0, bytes.size() / 2), "bytes where the header gives"},
           {std::string(bytes).replace(100, 1, 1, static_cast<char>(bytes[100] ^ 0x40)), "checksum mismatch"},
           {"TGRELIEX" + bytes.substr(8), "not a tangible relief file"}}) {
    test::write_text_file(relief_file, damaged);
    for (const std::string& f : {tgc, relief_file})
      fs::last_write_time(f, fs::last_write_time(depth) + std::chrono::seconds(5));
    const ViewState again = select();
    EXPECT_NE(again.relief_cache.find(relief_file + ": byte "), std::string::npos) << again.relief_cache;
    EXPECT_NE(again.relief_cache.find(reason), std::string::npos) << again.relief_cache;
    EXPECT_NE(again.relief_cache.find("built and wrote"), std::string::npos) << again.relief_cache;
  }
}

TEST(SceneSessionRelief, AReadOnlySceneIsBuiltEachTimeSayingWhy) {
  namespace fs = std::filesystem;
  const test::TempDir dir;
  write_sphere_scene_with_depth(dir.path());
  test::write_text_file((dir.path() / ".tangible").string(), "a file where the cache folder goes");
  SceneSession s = open_session(dir.path(), HapticsExtent::kView, ReliefMode::kFill);
  Expected<ViewState> v = s.select_view(0);
  ASSERT_TRUE(v) << v.error().message();
  EXPECT_EQ(v->relief_cache.rfind("built, not cached: ", 0), 0u) << v->relief_cache;
  EXPECT_GT(v->relief_faces, 0u);
}

TEST(ViewPrefetcher, BuildsTheWantedViewsInTheBackground) {
  const test::TempDir dir;
  write_sphere_scene_with_depth(dir.path());
  SceneSession s = open_session(dir.path(), HapticsExtent::kView, ReliefMode::kFill);
  ASSERT_FALSE(s.view_ready(0));
  ASSERT_FALSE(s.view_ready(1));
  {
    ViewPrefetcher prefetcher(s);
    prefetcher.want({1, 0});
    prefetcher.wait_idle();
    EXPECT_TRUE(s.view_ready(0));
    EXPECT_TRUE(s.view_ready(1));
    prefetcher.want({1});  // already built: nothing to do
    prefetcher.wait_idle();
  }
  // What the prefetcher built is what select_view hands out.
  Expected<ViewState> a = s.select_view(1);
  Expected<ViewState> b = s.select_view(1);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->model.get(), b->model.get());
  EXPECT_NE(a->relief, nullptr);
}

TEST(ViewPrefetcher, StopsWithViewsStillWaiting) {
  const test::TempDir dir;
  write_sphere_scene_with_depth(dir.path());
  SceneSession s = open_session(dir.path(), HapticsExtent::kView, ReliefMode::kFill);
  {
    ViewPrefetcher prefetcher(s);
    prefetcher.want({0, 1});
  }  // the destructor finishes the build under way and drops the rest
  Expected<ViewState> v = s.select_view(1);
  ASSERT_TRUE(v) << v.error().message();
}

}  // namespace
}  // namespace tangible

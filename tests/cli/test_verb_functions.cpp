// The verbs as functions (apps/tangible/verbs.h): run_info and run_render called directly, the
// summary checked field by field, and their errors returned rather than printed.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "../support/test_support.h"
#include "tangible/io/image.h"
#include "tangible/io/mesh_file.h"
#include "tangible/mesh/generate.h"
#include "tangible/scene/camera.h"
#include "tangible/scene/scene.h"
#include "tangible/scene/upright.h"
#include "verbs.h"

namespace tangible {
namespace {

TEST(VerbFunctions, RunInfoCountsAMeshAndBoundsIt) {
  test::TempDir dir;
  const std::string path = dir.file("sphere.ply");
  const TriangleMesh mesh = make_noisy_sphere(2, 0.0f, 1);
  ASSERT_TRUE(write_ply(path, mesh).ok());
  cli::InfoArgs args;
  args.input = path;
  const Expected<cli::InfoSummary> info = cli::run_info(args);
  ASSERT_TRUE(info.has_value()) << info.error().message();
  EXPECT_FALSE(info->scene);
  EXPECT_EQ(info->info["kind"], "mesh");
  EXPECT_EQ(info->info["file"], path);
  EXPECT_EQ(info->info["vertices"].get<std::uint32_t>(), mesh.vertex_count());
  EXPECT_EQ(info->info["faces"].get<std::uint32_t>(), mesh.face_count());
  Vec3f lo = mesh.position(0), hi = lo;
  for (std::uint32_t v = 1; v < mesh.vertex_count(); ++v) {
    lo = lo.cwiseMin(mesh.position(v));
    hi = hi.cwiseMax(mesh.position(v));
  }
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_EQ(info->info["bbox_min"][axis].get<float>(), lo[axis]) << axis;
    EXPECT_EQ(info->info["bbox_max"][axis].get<float>(), hi[axis]) << axis;
  }
}

TEST(VerbFunctions, RunInfoReturnsTheErrorNamingTheFile) {
  test::TempDir dir;
  cli::InfoArgs args;
  args.input = dir.file("missing.ply");
  const Expected<cli::InfoSummary> info = cli::run_info(args);
  ASSERT_FALSE(info.has_value());
  EXPECT_EQ(info.error().path, args.input);
}

// A tiny sample scene (6 photos of 64x48), made by the tangible program as a user would.
class VerbFunctionsSample : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>();
    scene_ = dir_->file("sample");
    const std::string command = std::string(TANGIBLE_CLI_PATH) + " make-sample " + scene_ +
                                " --triangles 4000 --views-per-row 2 --size 64x48 --json >/dev/null 2>&1";
    made_ = std::system(command.c_str()) == 0;
  }
  static void TearDownTestSuite() { dir_.reset(); }
  void SetUp() override { ASSERT_TRUE(made_) << "make-sample failed"; }

  static inline std::unique_ptr<test::TempDir> dir_;
  static inline std::string scene_;
  static inline bool made_ = false;
};

TEST_F(VerbFunctionsSample, RunRenderDrawsTheFirstViewWithTheCursorAtTheProxy) {
  cli::RenderArgs args;
  args.scene = scene_;
  args.out = dir_->file("frame.png");
  args.proxy = "0,0,0.5";
  args.size = "80x60";
  const Expected<cli::RenderSummary> r = cli::run_render(args);
  ASSERT_TRUE(r.has_value()) << r.error().message();
  EXPECT_FALSE(r->is_sequence());
  EXPECT_EQ(r->out, args.out);
  EXPECT_EQ(r->width, 80u);
  EXPECT_EQ(r->height, 60u);
  EXPECT_GT(r->view_faces, 0u);
  EXPECT_FALSE(r->renderer.empty());
  ASSERT_TRUE(r->cursor.has_value());
  EXPECT_EQ(r->cursor->world, Vec3f(0.0f, 0.0f, 0.5f));
  EXPECT_GT(r->cursor->radius_world, 0.0f);
  EXPECT_EQ(r->trace_markers, 0u);
  const Expected<Image> frame = read_image(args.out);
  ASSERT_TRUE(frame.has_value()) << frame.error().message();
  EXPECT_EQ(frame->width, 80u);
  EXPECT_EQ(frame->height, 60u);
}

// Where the cursor ends up is told apart, so that no case renders silently: in front of the
// sculpture, behind it, beside the frame, behind the camera.
TEST_F(VerbFunctionsSample, RunRenderSaysWhetherTheCursorIsVisibleOccludedOffScreenOrBehindTheCamera) {
  SceneLoadOptions options;
  options.load_points = false;
  const Expected<Scene> scene = load_scene(scene_, options);
  ASSERT_TRUE(scene.has_value()) << scene.error().message();
  const View& view = scene->views[find_view(*scene, "0")];
  const Vec3d centre = -view.camera_R_world.transpose() * view.camera_t_world;
  const Vec3d ahead = view.camera_R_world.row(2).transpose(), right = view.camera_R_world.row(0).transpose();
  const Expected<TriangleMesh> mesh = read_mesh(scene->mesh_path);
  ASSERT_TRUE(mesh.has_value()) << mesh.error().message();
  Vec3f lo = mesh->position(0), hi = lo;
  for (std::uint32_t v = 1; v < mesh->vertex_count(); ++v) {
    lo = lo.cwiseMin(mesh->position(v));
    hi = hi.cwiseMax(mesh->position(v));
  }
  const Vec3d to_sculpture = (0.5f * (lo + hi)).cast<double>() - centre;  // to the middle of the mesh's box
  const struct {
    Vec3d world;
    const char* state;
  } cases[] = {{centre + 0.3 * to_sculpture, "visible"},
               {centre + 3.0 * to_sculpture, "occluded"},
               {centre + to_sculpture.norm() * (ahead + 5.0 * right), "off-screen"},
               {centre - ahead, "behind-camera"}};
  for (const auto& c : cases) {
    cli::RenderArgs args;
    args.scene = scene_;
    args.view = "0";
    args.out = dir_->file(std::string(c.state) + ".png");
    args.proxy = std::to_string(c.world.x()) + "," + std::to_string(c.world.y()) + "," + std::to_string(c.world.z());
    const Expected<cli::RenderSummary> r = cli::run_render(args);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    ASSERT_TRUE(r->cursor.has_value()) << c.state;
    EXPECT_EQ(r->cursor->state, c.state) << args.proxy;
  }
}

// `tangible run SCENE --json` says where the surface lies in device mm; a press scripted from
// there (10 mm in front of the nearest point to 3 mm behind the median) touches it.
TEST_F(VerbFunctionsSample, RealThreadRunReportsTheSurfaceInDeviceMmAndAPressFromThereTouchesIt) {
  const auto run = [&](const std::string& script, const std::string& flags) {
    test::write_text_file(dir_->file("script.csv"), script);
    const std::string out = dir_->file("run.json");
    const std::string command = std::string(TANGIBLE_CLI_PATH) + " run " + scene_ +
                                " --device sim:" + dir_->file("script.csv") + " --json " + flags + " >" + out +
                                " 2>/dev/null";
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    return nlohmann::json::parse(test::read_text_file(out));
  };
  const nlohmann::json still = run("t_ms,dx_mm,dy_mm,dz_mm\n0,0,0,200\n50,0,0,200\n", "--workspace 200x150x100");
  EXPECT_EQ(still["workspace_mm"], nlohmann::json::array({200.0, 150.0, 100.0}));
  ASSERT_TRUE(still.contains("surface_mm")) << still.dump();
  const double nearest = still["surface_mm"]["nearest"], median = still["surface_mm"]["median"],
               farthest = still["surface_mm"]["farthest"];
  EXPECT_GE(nearest, median);
  EXPECT_GE(median, farthest);
  EXPECT_GT(still["surface_mm"]["vertices"].get<int>(), 0);
  EXPECT_EQ(still["contact_ticks"].get<int>(), 0);  // 200 mm out: in front of everything
  const std::string press = "t_ms,dx_mm,dy_mm,dz_mm\n0,0,0," + std::to_string(nearest + 10) + "\n500,0,0," +
                            std::to_string(median - 3) + "\n900,0,0," + std::to_string(median - 3) + "\n";
  const nlohmann::json pressed = run(press, "--workspace 200x150x100");
  EXPECT_GT(pressed["contact_ticks"].get<int>(), 100) << pressed.dump();
  EXPECT_EQ(pressed["pop_throughs"].get<int>(), 0);
}

TEST_F(VerbFunctionsSample, RunRenderReturnsABadViewAsAnErrorAndWritesNothing) {
  cli::RenderArgs args;
  args.scene = scene_;
  args.view = "no-such-view";
  args.out = dir_->file("never.png");
  const Expected<cli::RenderSummary> r = cli::run_render(args);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().message(), scene_ + ": no view with id or name no-such-view");
  EXPECT_FALSE(std::filesystem::exists(args.out));
}

TEST_F(VerbFunctionsSample, RunRenderChecksTheSequenceCountBeforeOpeningTheScene) {
  cli::RenderArgs args;
  args.scene = dir_->file("no-scene-here");
  args.out = dir_->file("frames");
  args.sequence = 0;
  const Expected<cli::RenderSummary> r = cli::run_render(args);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().message(), "--sequence 0: expected 1 to 100000 frames");
}

// A portrait photo of the shared scene (EXIF orientation 6) renders portrait, the photo turned
// clockwise, and the cursor's ball sits where the turned photo shows its point: the expected
// pixel comes from the stored camera, turned by hand.
TEST(SharedUprightRender, PortraitViewShowsTheBallWhereTheTurnedPhotoShowsItsPoint) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  const std::string folder = (test::shared_data() / "monstree").string();
  SceneLoadOptions stored_options;
  stored_options.upright = false;
  stored_options.load_points = false;
  const Expected<Scene> stored = load_scene(folder, stored_options);
  ASSERT_TRUE(stored.has_value()) << stored.error().message();
  const View* view = nullptr;
  for (const View& v : stored->views)
    if (v.exif_orientation == 6) view = view ? view : &v;
  ASSERT_NE(view, nullptr);
  const ViewCamera camera = ViewCamera::of_photo(*view);
  const std::uint32_t w = view->camera.width, h = view->camera.height;
  ASSERT_GT(w, h) << "stored landscape";

  // A point on the ray through an off-centre pixel, in front of every mesh vertex the view sees.
  const Expected<TriangleMesh> mesh = read_mesh(stored->mesh_path);
  ASSERT_TRUE(mesh.has_value()) << mesh.error().message();
  double nearest = 1e30;
  for (std::uint32_t i = 0; i < mesh->vertex_count(); ++i) {
    const Vec3d c = camera.camera_from_world(mesh->position(i).cast<double>());
    if (c.z() > 0 && camera.in_image(camera.ideal_pixel_from_camera(c))) nearest = std::min(nearest, c.z());
  }
  const Eigen::Vector2d stored_px(0.40 * w, 0.66 * h);
  const Vec3d point = camera.world_from_camera(camera.camera_from_ideal_pixel(stored_px, 0.6 * nearest));

  cli::RenderArgs args;
  args.scene = folder;
  args.view = view->name;
  test::TempDir dir;
  args.out = dir.file("portrait.png");
  args.proxy = fmt::format("{:.9g},{:.9g},{:.9g}", point.x(), point.y(), point.z());
  args.cursor_radius_mm = 1.0;
  const Expected<cli::RenderSummary> r = cli::run_render(args);
  ASSERT_TRUE(r.has_value()) << r.error().message();
  EXPECT_EQ(r->width, h);  // the photo's own size, turned
  EXPECT_EQ(r->height, w);
  ASSERT_TRUE(r->cursor.has_value());
  EXPECT_EQ(r->cursor->state, "visible");
  const Eigen::Vector2d expected = turned_pixel_clockwise(stored_px, w, h, 1);
  ASSERT_TRUE(r->cursor->frame_pixel.has_value());
  EXPECT_LT((*r->cursor->frame_pixel - expected).norm(), 0.5);

  // In the PNG: the ball's red disc (its shaded rim included) is centred there, and elsewhere
  // the frame is the stored photo turned clockwise, not counter-clockwise.
  const Expected<Image> frame = read_image(args.out);
  ASSERT_TRUE(frame.has_value()) << frame.error().message();
  ASSERT_EQ(frame->width, h);
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  std::uint32_t red = 0;
  for (std::uint32_t y = 0; y < frame->height; ++y)
    for (std::uint32_t x = 0; x < frame->width; ++x) {
      const std::uint8_t* p = frame->at(x, y);
      const Eigen::Vector2d centre(x + 0.5, y + 0.5);
      if (p[0] > 60 && 2 * p[1] < p[0] && 2 * p[2] < p[0] && (centre - expected).norm() < 300) {
        lo = lo.cwiseMin(centre);
        hi = hi.cwiseMax(centre);
        ++red;
      }
    }
  ASSERT_GT(red, 20u);
  EXPECT_LT((0.5 * (lo + hi) - expected).norm(), 3.0) << "red from " << lo.transpose() << " to " << hi.transpose();
  const Expected<Image> photo = read_image(view->image_path);
  ASSERT_TRUE(photo.has_value()) << photo.error().message();
  auto mean_difference = [&](const Image& turned) {
    double sum = 0;
    std::uint32_t n = 0;
    for (std::uint32_t y = 20; y < frame->height; y += 97)
      for (std::uint32_t x = 20; x < frame->width; x += 89) {
        if ((Eigen::Vector2d(x, y) - expected).norm() < 150) continue;
        for (int c = 0; c < 3; ++c) sum += std::abs(frame->at(x, y)[c] - turned.at(x, y)[c]);
        ++n;
      }
    return sum / (3.0 * n);
  };
  const double clockwise = mean_difference(turned_clockwise(*photo, 1));
  const double counter = mean_difference(turned_clockwise(*photo, 3));
  EXPECT_LT(clockwise, 8.0);
  EXPECT_GT(counter, 3 * clockwise + 10);
}

// The COLMAP layout of docs/your-own-scene.md (dense/images, dense/sparse, dense/meshed-*.ply),
// made of the shared COLMAP model, the shared photos (half the camera's size, undistorted by
// MVE) and the shared mesh, moved into the COLMAP frame by the similarity that maps MVE's
// camera centres onto COLMAP's. It loads with the camera scaled to the photos, and its frame
// shows the mesh where the MVE scene's frame of the same photo does.
TEST(SharedColmapLayout, RendersTheModelWithThePhotosAndTheMeshWhereTheDocsPutThem) {
  TANGIBLE_REQUIRE_SHARED("monstree/colmap");
  namespace fs = std::filesystem;
  const fs::path shared = test::shared_data() / "monstree";
  SceneLoadOptions mve_options;
  mve_options.load_points = false;
  const Expected<Scene> mve = load_scene(shared.string(), mve_options);
  ASSERT_TRUE(mve.has_value()) << mve.error().message();
  SceneLoadOptions model_only;
  model_only.require_images = false;
  model_only.find_mesh = false;
  model_only.load_points = false;
  const Expected<Scene> colmap = load_scene((shared / "colmap").string(), model_only);
  ASSERT_TRUE(colmap.has_value()) << colmap.error().message();

  test::TempDir dir;
  const fs::path dense = dir.path() / "dense";
  fs::create_directories(dense / "images");
  fs::create_directories(dense / "sparse");
  for (const char* file : {"cameras.txt", "images.txt", "points3D.txt"})
    fs::create_symlink(shared / "colmap" / file, dense / "sparse" / file);
  Eigen::Matrix3Xd mve_centres(3, colmap->views.size()), colmap_centres(3, colmap->views.size());
  for (std::size_t i = 0; i < colmap->views.size(); ++i) {
    const View& c = colmap->views[i];
    const std::uint32_t m = find_view(*mve, fs::path(c.name).stem().string());
    ASSERT_NE(m, kInvalidId) << c.name;
    fs::create_symlink(mve->views[m].image_path, dense / "images" / c.name);
    mve_centres.col(static_cast<Eigen::Index>(i)) = mve->views[m].center();
    colmap_centres.col(static_cast<Eigen::Index>(i)) = c.center();
  }
  const Eigen::Matrix4d colmap_from_mve = Eigen::umeyama(mve_centres, colmap_centres, true);
  Expected<TriangleMesh> mesh = read_mesh(mve->mesh_path);
  ASSERT_TRUE(mesh.has_value()) << mesh.error().message();
  for (std::size_t v = 0; v < mesh->positions.size(); v += 3) {
    const Eigen::Vector4d p(mesh->positions[v], mesh->positions[v + 1], mesh->positions[v + 2], 1);
    const Eigen::Vector4d q = colmap_from_mve * p;
    for (int k = 0; k < 3; ++k) mesh->positions[v + k] = static_cast<float>(q[k]);
  }
  ASSERT_TRUE(write_ply((dense / "meshed-poisson.ply").string(), *mesh).ok());

  const Expected<Scene> layout = load_scene(dense.string(), mve_options);
  ASSERT_TRUE(layout.has_value()) << layout.error().message();
  EXPECT_EQ(layout->views.size(), 23u);
  EXPECT_EQ(layout->mesh_path, (dense / "meshed-poisson.ply").string());
  EXPECT_EQ(layout->views[0].camera.width, 2016u);
  bool scaled = false;
  for (const std::string& w : layout->warnings)
    scaled |= w.find("the camera is scaled to the photo") != std::string::npos;
  EXPECT_TRUE(scaled);

  // The tinted (tangible) pixels of one photo in both scenes, at a quarter of its size.
  auto tinted = [&](const std::string& scene, bool no_upright) {
    std::vector<bool> mask;
    Image plain, tint;
    for (bool with_tint : {false, true}) {
      cli::RenderArgs args;
      args.scene = scene;
      args.view = "IMG_1025.JPG";
      if (scene == shared.string()) args.view = "IMG_1025";
      args.size = "504x378";
      args.tint = with_tint;
      args.no_upright = no_upright;
      args.out = dir.file(with_tint ? "tint.png" : "plain.png");
      const Expected<cli::RenderSummary> r = cli::run_render(args);
      EXPECT_TRUE(r.has_value()) << r.error().message();
      Expected<Image> frame = read_image(args.out);
      EXPECT_TRUE(frame.has_value());
      (with_tint ? tint : plain) = frame ? std::move(*frame) : Image{};
    }
    for (std::size_t i = 0; i + 3 < plain.pixels.size() && plain.pixels.size() == tint.pixels.size(); i += 4)
      mask.push_back(std::abs(plain.pixels[i] - tint.pixels[i]) + std::abs(plain.pixels[i + 1] - tint.pixels[i + 1]) +
                         std::abs(plain.pixels[i + 2] - tint.pixels[i + 2]) >
                     6);
    return mask;
  };
  const std::vector<bool> from_mve = tinted(shared.string(), true), from_colmap = tinted(dense.string(), false);
  ASSERT_EQ(from_mve.size(), 504u * 378u);
  ASSERT_EQ(from_colmap.size(), from_mve.size());
  std::size_t both = 0, either = 0, colmap_count = 0;
  for (std::size_t i = 0; i < from_mve.size(); ++i) {
    both += from_mve[i] && from_colmap[i];
    either += from_mve[i] || from_colmap[i];
    colmap_count += from_colmap[i];
  }
  const double iou = static_cast<double>(both) / static_cast<double>(either);
  std::cout << "[ colmap   ] tangible pixels: COLMAP layout " << colmap_count << ", IoU with the MVE scene " << iou
            << "\n";
  EXPECT_GT(colmap_count, from_mve.size() / 4);
  EXPECT_GT(iou, 0.9);

  // No depth maps in a COLMAP layout: the relief comes from the mesh and the fill, and still
  // makes every view tangible.
  cli::InfoArgs info_args;
  info_args.input = dense.string();
  info_args.tangible = true;
  const Expected<cli::InfoSummary> info = cli::run_info(info_args);
  ASSERT_TRUE(info.has_value()) << info.error().message();
  double lowest_mesh = 1, lowest_relief = 1;
  for (const auto& v : info->info["views"]) {
    const auto& t = v["tangible"];
    EXPECT_EQ(t["with_depth_map"].get<double>(), t["mesh"].get<double>()) << v["name"];
    lowest_mesh = std::min(lowest_mesh, t["mesh"].get<double>());
    lowest_relief = std::min(lowest_relief, t["with_relief"].get<double>());
  }
  std::cout << "[ colmap   ] tangible: the mesh alone at least " << lowest_mesh << " of each photo, with the relief "
            << lowest_relief << "\n";
  EXPECT_GE(lowest_relief, 0.99);
}

}  // namespace
}  // namespace tangible

// The verbs as functions (apps/tangible/verbs.h): run_info and run_render called directly, the
// summary checked field by field, and their errors returned rather than printed.
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/test_support.h"
#include "tangible/io/image.h"
#include "tangible/io/mesh_file.h"
#include "tangible/mesh/generate.h"
#include "tangible/scene/scene.h"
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

}  // namespace
}  // namespace tangible

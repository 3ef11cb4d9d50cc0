// The device's own workspace and force in a run: the choice of box and clamp (cli_common.h),
// and `tangible run --json` through the stand-in HD and DHD libraries (fake_hd.cpp,
// fake_dhd.cpp), which report their own workspaces and forces.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../scene/scene_fixtures.h"
#include "../support/test_support.h"
#include "cli_common.h"
#include "tangible/io/mesh_file.h"
#include "tangible/mesh/generate.h"

namespace tangible {
namespace {

using cli::DeviceFlags;
using cli::WorkspaceSource;

TEST(DeviceWorkspace, ComesFromTheFlagThenTheDeviceThenTheDefault) {
  DeviceFlags flags;
  const DeviceLimits none;  // sim, udp, mouse: the Touch's numbers, not reported
  Expected<cli::DeviceWorkspace> w = cli::device_workspace_of(flags, none);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->source, WorkspaceSource::kDefault);
  EXPECT_EQ(w->box.size_mm, Vec3d(160, 120, 70));
  EXPECT_EQ(w->box.center_mm, Vec3d::Zero());

  DeviceLimits hd;
  hd.workspace_min_mm = Vec3f(-100, -50, -40);
  hd.workspace_max_mm = Vec3f(100, 50, 60);
  hd.reports_workspace = true;
  w = cli::device_workspace_of(flags, hd);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->source, WorkspaceSource::kDevice);
  EXPECT_EQ(w->box.size_mm, Vec3d(200, 100, 100));
  EXPECT_EQ(w->box.center_mm, Vec3d(0, 0, 10));

  DeviceLimits empty = hd;  // a box with no volume is no workspace
  empty.workspace_max_mm.x() = -100;
  w = cli::device_workspace_of(flags, empty);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->source, WorkspaceSource::kDefault);

  flags.workspace = "120x90x50";
  w = cli::device_workspace_of(flags, hd);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->source, WorkspaceSource::kFlag);
  EXPECT_EQ(w->box.size_mm, Vec3d(120, 90, 50));
  EXPECT_EQ(w->box.center_mm, Vec3d::Zero());
  flags.workspace = "120x90";
  EXPECT_FALSE(cli::device_workspace_of(flags, hd));
  EXPECT_STREQ(cli::to_string(WorkspaceSource::kDevice), "device");
}

TEST(DeviceForceClamp, FollowsTheDevicesNominalForceWhenSmaller) {
  DeviceFlags flags;
  const float preset = cli::preset_params("god-object").max_force_N;
  EXPECT_FLOAT_EQ(cli::force_params("god-object", flags).max_force_N, preset);
  DeviceLimits touch_continuous;
  touch_continuous.max_force_N = 0.9f;  // OpenHaptics: the nominal continuous force
  EXPECT_FLOAT_EQ(cli::force_params("god-object", flags, &touch_continuous).max_force_N, 0.9f);
  DeviceLimits omega;
  omega.max_force_N = 12.0f;
  EXPECT_FLOAT_EQ(cli::force_params("god-object", flags, &omega).max_force_N, preset);
  flags.max_force_N = 2.0f;  // asked for: as asked (the servo loop still holds the device to its own)
  EXPECT_FLOAT_EQ(cli::force_params("god-object", flags, &touch_continuous).max_force_N, 2.0f);
}

using RunResult = test::CommandResult;

// A two-view MVE scene around a unit sphere (its mesh as surface-clean.ply), for `tangible run`.
class DeviceCli : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = dir_.path() / "scene";
    test::write_mve_view(scene_, 0, test::mve_meta(0, "front", 0.8, Eigen::Matrix3d::Identity(), Vec3d(0, 0, 4)));
    const Eigen::Matrix3d r = test::rotation_about(Vec3d::UnitY(), 0.4);
    test::write_mve_view(scene_, 1, test::mve_meta(1, "side", 0.8, r, Vec3d(0, 0, 4)));
    ASSERT_TRUE(write_ply((scene_ / "surface-clean.ply").string(), make_noisy_sphere(3, 0.0f, 1)).ok());
  }

  // `tangible run SCENE ARGS --json` with `environment` before it.
  RunResult run(const std::string& args, const std::string& environment) const {
    return test::run_command(environment + " " + TANGIBLE_CLI_PATH + " run " + scene_.string() + " " + args +
                                 " --seconds 0.3 --no-realtime --json",
                             dir_.file("stderr.txt"));
  }

  static std::array<double, 3> triple(const nlohmann::json& j) {
    return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
  }

  test::TempDir dir_;
  std::filesystem::path scene_;
};

const std::string kFakeHd = std::string("TANGIBLE_HD_LIBRARY=") + TANGIBLE_FAKE_HD_PATH;
const std::string kFakeDhd = std::string("TANGIBLE_DHD_LIBRARY=") + TANGIBLE_FAKE_DHD_PATH;

// The Touch's HD_USABLE_WORKSPACE_DIMENSIONS (here 200 x 120 x 80 mm about (10, 0, 10)) is the
// box the view is fitted to, and its nominal continuous force (0.9 N) the clamp; --workspace
// and --max-force win where given.
TEST_F(DeviceCli, RealThreadRunFitsTheViewToTheHdWorkspace) {
  const std::string env = kFakeHd + " TANGIBLE_FAKE_HD_WORKSPACE=-90,-60,-30,110,60,50";
  const RunResult r = run("--device openhaptics", env);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["device"]["name"], "openhaptics");
  EXPECT_EQ(j["workspace_source"], "device");
  EXPECT_EQ(triple(j["workspace_mm"]), (std::array<double, 3>{200, 120, 80}));
  EXPECT_EQ(triple(j["workspace_center_mm"]), (std::array<double, 3>{10, 0, 10}));
  EXPECT_FLOAT_EQ(j["max_force_N"].get<float>(), 0.9f);
  EXPECT_EQ(j["clock"], "device");
  EXPECT_GT(j["ticks"].get<double>(), 100);

  // The view was fitted to that box: the same size given as --workspace (about the origin)
  // puts the surface 10 mm lower along device z, where the device's box centre is.
  const RunResult same_size = run("--device openhaptics --workspace 200x120x80", env);
  ASSERT_EQ(same_size.exit_code, 0) << same_size.err;
  const auto k = nlohmann::json::parse(same_size.out);
  ASSERT_TRUE(j.contains("surface_mm") && k.contains("surface_mm")) << r.out;
  EXPECT_NEAR(j["surface_mm"]["median"].get<double>(), k["surface_mm"]["median"].get<double>() + 10, 1e-2);

  const RunResult flagged = run("--device openhaptics --workspace 100x80x60 --max-force 0.5", env);
  ASSERT_EQ(flagged.exit_code, 0) << flagged.err;
  const auto f = nlohmann::json::parse(flagged.out);
  EXPECT_EQ(f["workspace_source"], "flag");
  EXPECT_EQ(triple(f["workspace_mm"]), (std::array<double, 3>{100, 80, 60}));
  EXPECT_EQ(triple(f["workspace_center_mm"]), (std::array<double, 3>{0, 0, 0}));
  EXPECT_FLOAT_EQ(f["max_force_N"].get<float>(), 0.5f);
  EXPECT_EQ(flagged.err.find("--max-force"), std::string::npos) << flagged.err;

  // Above the device's nominal force: as asked, with a warning that the device's limit holds.
  const RunResult above = run("--device openhaptics --max-force 2", env);
  ASSERT_EQ(above.exit_code, 0) << above.err;
  EXPECT_NE(above.err.find("--max-force 2 N is above the device's 0.9 N; forces stay within 0.9 N"), std::string::npos)
      << above.err;
}

// A Force Dimension omega.3 reports its type's workspace, a 150 mm cube; its 12 N is above the
// preset's clamp, which stays. DHD is polled on the loop's own clock.
TEST_F(DeviceCli, RealThreadRunFitsTheViewToTheDhdWorkspace) {
  const RunResult r = run("--device dhd", kFakeDhd);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["device"]["name"], "dhd");
  EXPECT_EQ(j["workspace_source"], "device");
  EXPECT_EQ(triple(j["workspace_mm"]), (std::array<double, 3>{150, 150, 150}));
  EXPECT_FLOAT_EQ(j["max_force_N"].get<float>(), cli::preset_params("god-object").max_force_N);
  EXPECT_EQ(j["clock"], "loop");

  const RunResult flagged = run("--device dhd --workspace 90x60x40", kFakeDhd);
  ASSERT_EQ(flagged.exit_code, 0) << flagged.err;
  const auto f = nlohmann::json::parse(flagged.out);
  EXPECT_EQ(f["workspace_source"], "flag");
  EXPECT_EQ(triple(f["workspace_mm"]), (std::array<double, 3>{90, 60, 40}));
}

// A device that reports no workspace (the sim) keeps the Touch's default box.
TEST_F(DeviceCli, RunOnASimDeviceKeepsTheDefaultBox) {
  test::write_text_file(dir_.file("t.csv"), "t_ms,x,y,z\n0,0,0,1.3\n100,0,0,1.3\n");
  const RunResult r = run("--device sim:" + dir_.file("t.csv"), "");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["workspace_source"], "default");
  EXPECT_EQ(triple(j["workspace_mm"]), (std::array<double, 3>{160, 120, 70}));
  EXPECT_EQ(j["clock"], "loop");
}

}  // namespace
}  // namespace tangible

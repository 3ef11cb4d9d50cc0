// The `tangible` program as a user runs it: exit codes, one JSON object on stdout, one error
// line on stderr naming the file.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/test_support.h"
#include "tangible/io/mesh_file.h"
#include "tangible/mesh/generate.h"

namespace tangible {
namespace {

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

// Runs the tangible binary with `args` (shell-quoted by the caller), capturing both streams.
RunResult run_tangible(const std::string& args, const test::TempDir& dir) {
  const std::string err_path = dir.file("stderr.txt");
  const std::string command = std::string(TANGIBLE_CLI_PATH) + " " + args + " 2>" + err_path;
  RunResult r;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer{};
  std::size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = test::read_text_file(err_path);
  return r;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    mesh_path_ = dir_.file("sphere.ply");
    TriangleMesh m = make_noisy_sphere(3, 0.02f, 4);
    duplicates_ = split_into_duplicates(m, 0.05, 4);
    faces_ = m.face_count();
    ASSERT_TRUE(write_ply(mesh_path_, m).ok());
  }
  test::TempDir dir_;
  std::string mesh_path_;
  std::uint32_t duplicates_ = 0, faces_ = 0;
};

TEST_F(Cli, PrepJsonHasEveryPromisedKey) {
  const RunResult r = run_tangible("prep " + mesh_path_ + " -o " + dir_.file("s.tgc") + " --json --quiet", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"vertices_in", "faces_in", "duplicate_groups", "duplicate_vertices",
                          "faces_removed_duplicate_vertices", "faces_removed_zero_area", "faces_removed_duplicate",
                          "vertices", "faces", "edges", "boundary_edges", "nonmanifold_edges",
                          "inconsistent_orientation_edges", "grid", "bytes_total", "seconds"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* key : {"dims", "cell_size", "max_faces_per_cell", "mean_faces_per_nonempty_cell", "bytes"})
    EXPECT_TRUE(j["grid"].contains(key)) << key;
  EXPECT_EQ(j["duplicate_vertices"].get<std::uint32_t>(), duplicates_);
  EXPECT_EQ(j["faces"].get<std::uint32_t>(), faces_);
  EXPECT_EQ(j["boundary_edges"].get<std::uint32_t>(), 0u);
  for (const char* step : {"read", "clean", "topology", "grid", "write"}) EXPECT_TRUE(j["seconds"].contains(step)) << step;
}

TEST_F(Cli, InfoReadsTheCacheThatPrepWrote) {
  ASSERT_EQ(run_tangible("prep " + mesh_path_ + " -o " + dir_.file("s.tgc") + " --quiet", dir_).exit_code, 0);
  const RunResult r = run_tangible("info " + dir_.file("s.tgc") + " --json", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["kind"], "cache");
  EXPECT_EQ(j["faces"].get<std::uint32_t>(), faces_);
  EXPECT_EQ(j["bbox_min"].size(), 3u);
}

TEST_F(Cli, BadInputExitsTwoWithOneLineNamingTheFile) {
  const std::string bad = dir_.file("broken.ply");
  test::write_text_file(bad, "ply\nformat binary_little_endian 1.0\nelement vertex 100000000\nproperty float x\n"
                             "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                             "end_header\n");
  const RunResult r = run_tangible("prep " + bad + " --json", dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find("broken.ply"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST_F(Cli, MissingFileAndBadUsageExitTwo) {
  EXPECT_EQ(run_tangible("info " + dir_.file("nope.ply"), dir_).exit_code, 2);
  EXPECT_EQ(run_tangible("prep", dir_).exit_code, 2);
  EXPECT_EQ(run_tangible("no-such-verb", dir_).exit_code, 2);
  EXPECT_EQ(run_tangible("prep " + mesh_path_ + " --max-faces-per-cell 0", dir_).exit_code, 2);
}

TEST_F(Cli, EveryVerbHasHelp) {
  for (const char* verb : {"info", "prep", "make-mesh", "project", "check-alignment", "replay", "run"}) {
    const RunResult r = run_tangible(std::string(verb) + " --help", dir_);
    EXPECT_EQ(r.exit_code, 0) << verb;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << verb;
  }
}

TEST_F(Cli, FailedCacheWriteLeavesNoFile) {
  const RunResult r = run_tangible("prep " + mesh_path_ + " -o /nonexistent-dir/x.tgc --quiet", dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent-dir/x.tgc"), std::string::npos) << r.err;
}

TEST_F(Cli, ReplayWritesTheTraceAndCountsNoPopThrough) {
  // Press down into the sphere's north pole and come back out.
  test::write_text_file(dir_.file("t.csv"), "t_ms,x,y,z\n0,0,0,1.3\n100,0,0,0.95\n200,0.05,0,0.95\n300,0,0,1.3\n");
  const RunResult r = run_tangible("replay " + mesh_path_ + " --trajectory " + dir_.file("t.csv") + " --out " +
                                       dir_.file("trace.csv") + " --preset smooth --json", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["ticks"].get<int>(), 301);
  EXPECT_GT(j["contact_ticks"].get<int>(), 50);
  EXPECT_EQ(j["pop_throughs"].get<int>(), 0);
  for (const char* key : {"p50", "p99", "p999", "max"}) EXPECT_TRUE(j["query_ns"].contains(key)) << key;
  const std::string trace = test::read_text_file(dir_.file("trace.csv"));
  EXPECT_EQ(trace.rfind("tick,t_ms,hip_x,hip_y,hip_z,proxy_x,proxy_y,proxy_z,fx,fy,fz,contact,primitive_kind,primitive_id,"
                        "iterations,query_ns\n", 0), 0u);
  EXPECT_EQ(std::count(trace.begin(), trace.end(), '\n'), 302);
}

TEST_F(Cli, RunHoldsTheRealTimeLoopForHalfASecond) {
  test::write_text_file(dir_.file("t.csv"), "t_ms,x,y,z\n0,0,0,1.3\n200,0,0,0.95\n400,0,0,1.3\n");
  const RunResult r = run_tangible("run " + mesh_path_ + " --device sim:" + dir_.file("t.csv") + " --seconds 0.5 --json", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"ticks", "rate_hz", "tick_ns", "late_100us", "late_1ms", "lost_trace_samples", "contact_ticks",
                          "pop_throughs"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["rate_hz"].get<double>(), 1000.0, 5.0);
  EXPECT_EQ(j["lost_trace_samples"].get<int>(), 0);
  EXPECT_EQ(j["pop_throughs"].get<int>(), 0);
}

TEST_F(Cli, RunWithoutOpenHapticsExitsTwoAndSaysWhatToDo) {
  const RunResult r = run_tangible("run " + mesh_path_ + " --device openhaptics --seconds 0.1", dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("udp"), std::string::npos) << r.err;
}

TEST(CliScene, CheckAlignmentOnTheRealMveSceneIsSubPixel) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  test::TempDir dir;
  const RunResult r = run_tangible("check-alignment " + (test::shared_data() / "monstree").string() + " --json", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"mean_px", "median_px", "p95_px", "points", "views"}) EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_LT(j["median_px"].get<double>(), 1.0);
  EXPECT_LT(j["p95_px"].get<double>(), 3.0);
  ASSERT_EQ(j["views"].size(), 23u);
  for (const char* key : {"id", "name", "points", "median_px", "p95_px"}) EXPECT_TRUE(j["views"][0].contains(key)) << key;
}

TEST(CliScene, CheckAlignmentOnTheColmapModelMatchesColmapsOwnError) {
  TANGIBLE_REQUIRE_SHARED("monstree/colmap/images.txt");
  test::TempDir dir;
  const RunResult r = run_tangible("check-alignment " + (test::shared_data() / "monstree/colmap").string() + " --json", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["mean_px"].get<double>(), 1.26, 0.05 * 1.26);
}

TEST(CliScene, InfoListsTheViewsOfAScene) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  test::TempDir dir;
  const RunResult r = run_tangible("info " + (test::shared_data() / "monstree").string() + " --json", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("views"));
  EXPECT_EQ(j["views"].size(), 23u);
}

TEST(CliScene, ProjectWritesPixelsAndRejectsBadPoints) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  test::TempDir dir;
  const std::string scene = (test::shared_data() / "monstree").string();
  test::write_text_file(dir.file("p.csv"), "x,y,z\n0.5,-1.0,9.0\n");
  const RunResult ok = run_tangible("project " + scene + " --view 5 --points " + dir.file("p.csv") + " --out " + dir.file("q.csv"), dir);
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const std::string q = test::read_text_file(dir.file("q.csv"));
  EXPECT_EQ(q.rfind("u,v,depth,visible", 0), 0u) << q;
  test::write_text_file(dir.file("bad.csv"), "x,y,z\n0.5,oops,9.0\n");
  const RunResult bad = run_tangible("project " + scene + " --view 5 --points " + dir.file("bad.csv"), dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.csv"), std::string::npos) << bad.err;
}

TEST(CliScene, MissingSceneExitsTwo) {
  test::TempDir dir;
  EXPECT_EQ(run_tangible("check-alignment " + dir.file("no-such-scene"), dir).exit_code, 2);
}

// `tangible run SCENE`: a press straight in along device -z at the box centre of view 0, from
// the box's near face (z = 34 mm) to 8 mm past the surface (which lies at z = 26 mm there,
// SharedSceneSession.PressAlongDeviceZAtTheBoxCentreMeetsTheSurface), in device millimetres.
void write_scene_press(const test::TempDir& dir) {
  test::write_text_file(dir.file("press.csv"), "t_ms,dx_mm,dy_mm,dz_mm\n0,0,0,34\n400,0,0,18\n1000,0,0,18\n");
}

TEST(CliScene, RunOnTheRealSceneHoldsTheCursorOnTheSurface) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  test::TempDir dir;
  write_scene_press(dir);
  const RunResult r = run_tangible("run " + (test::shared_data() / "monstree").string() + " --device sim:" +
                                       dir.file("press.csv") + " --view 0 --seconds 1 --json", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["ticks"].get<int>(), 500);
  EXPECT_GT(j["contact_ticks"].get<int>(), 0);
  EXPECT_EQ(j["pop_throughs"].get<int>(), 0);
  ASSERT_TRUE(j.contains("view"));
  EXPECT_EQ(j["view"]["index"].get<int>(), 0);
  EXPECT_EQ(j["view"]["id"].get<int>(), 0);
  EXPECT_EQ(j["view"]["name"], "IMG_1025");
  EXPECT_EQ(j["haptics"], "full");
}

TEST(CliScene, RunWithViewHapticsTouchesTheViewByName) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  test::TempDir dir;
  write_scene_press(dir);
  const RunResult r = run_tangible("run " + (test::shared_data() / "monstree").string() + " --device sim:" +
                                       dir.file("press.csv") + " --view IMG_1025 --haptics view --seconds 1 --json", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["view"]["id"].get<int>(), 0);
  EXPECT_EQ(j["haptics"], "view");
  EXPECT_GT(j["contact_ticks"].get<int>(), 0);
  EXPECT_EQ(j["pop_throughs"].get<int>(), 0);
}

TEST(CliScene, RunWithAnUnknownViewExitsTwoWithOneLine) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  test::TempDir dir;
  write_scene_press(dir);
  const RunResult r = run_tangible("run " + (test::shared_data() / "monstree").string() + " --device sim:" +
                                       dir.file("press.csv") + " --view 99 --seconds 1 --json", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("--view 99"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST_F(Cli, RunOnAMeshRefusesSceneOptions) {
  test::write_text_file(dir_.file("t.csv"), "t_ms,x,y,z\n0,0,0,1.3\n100,0,0,1.3\n");
  const std::string base = "run " + mesh_path_ + " --device sim:" + dir_.file("t.csv") + " --seconds 0.1";
  const RunResult view = run_tangible(base + " --view 0", dir_);
  EXPECT_EQ(view.exit_code, 2);
  EXPECT_NE(view.err.find("--view needs a scene folder"), std::string::npos) << view.err;
  const RunResult haptics = run_tangible(base + " --haptics view", dir_);
  EXPECT_EQ(haptics.exit_code, 2);
  EXPECT_NE(haptics.err.find("--haptics needs a scene folder"), std::string::npos) << haptics.err;
  const RunResult mesh = run_tangible(base + " --mesh " + mesh_path_, dir_);
  EXPECT_EQ(mesh.exit_code, 2);
  EXPECT_NE(mesh.err.find("--mesh needs a scene folder"), std::string::npos) << mesh.err;
}

TEST_F(Cli, RunOnAFolderThatIsNoSceneExitsTwo) {
  test::write_text_file(dir_.file("t.csv"), "t_ms,x,y,z\n0,0,0,1.3\n100,0,0,1.3\n");
  const RunResult r = run_tangible("run " + dir_.path().string() + " --device sim:" + dir_.file("t.csv"), dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a scene"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace tangible

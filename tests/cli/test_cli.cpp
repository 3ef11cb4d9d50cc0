// The `tangible` program as a user runs it: exit codes, one JSON object on stdout, one error
// line on stderr naming the file.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/test_support.h"
#include "tangible/io/image.h"
#include "tangible/io/mesh_file.h"
#include "tangible/mesh/generate.h"

namespace tangible {
namespace {

using RunResult = test::CommandResult;

// Runs the tangible binary with `args` (shell-quoted by the caller), capturing both streams.
RunResult run_tangible(const std::string& args, const test::TempDir& dir, const std::string& environment = {}) {
  // The verbs that open OpenGL run without LSan's leak check under ASan: Mesa's driver leaves
  // small blocks in a library it unloads, which LSan cannot name (scripts/test does the same
  // for the tests labelled gl). Every other ASan check stays on.
  const bool opengl = args.rfind("render", 0) == 0 || args.rfind("make-sample", 0) == 0 || args.rfind("view", 0) == 0;
  const std::string command = std::string(opengl ? "ASAN_OPTIONS=\"${ASAN_OPTIONS:-}:detect_leaks=0\" " : "") +
                              (environment.empty() ? "" : environment + " ") + TANGIBLE_CLI_PATH + " " + args;
  return test::run_command(command, dir.file("stderr.txt"));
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
  for (const char* key :
       {"vertices_in", "faces_in", "duplicate_groups", "duplicate_vertices", "faces_removed_duplicate_vertices",
        "faces_removed_zero_area", "faces_removed_duplicate", "vertices", "faces", "edges", "boundary_edges",
        "nonmanifold_edges", "inconsistent_orientation_edges", "grid", "bytes_total", "seconds"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* key : {"dims", "cell_size", "max_faces_per_cell", "mean_faces_per_nonempty_cell", "bytes"})
    EXPECT_TRUE(j["grid"].contains(key)) << key;
  EXPECT_EQ(j["duplicate_vertices"].get<std::uint32_t>(), duplicates_);
  EXPECT_EQ(j["faces"].get<std::uint32_t>(), faces_);
  EXPECT_EQ(j["boundary_edges"].get<std::uint32_t>(), 0u);
  EXPECT_FALSE(j.contains("surface_cells"));
  for (const char* step : {"read", "clean", "topology", "grid", "write"})
    EXPECT_TRUE(j["seconds"].contains(step)) << step;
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
  test::write_text_file(bad,
                        "ply\nformat binary_little_endian 1.0\nelement vertex 100000000\nproperty float x\n"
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
                                       dir_.file("trace.csv") + " --preset smooth --json",
                                   dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["ticks"].get<int>(), 301);
  EXPECT_GT(j["contact_ticks"].get<int>(), 50);
  EXPECT_EQ(j["pop_throughs"].get<int>(), 0);
  for (const char* key : {"p50", "p99", "p999", "max"}) EXPECT_TRUE(j["query_ns"].contains(key)) << key;
  const std::string trace = test::read_text_file(dir_.file("trace.csv"));
  EXPECT_EQ(
      trace.rfind("tick,t_ms,hip_x,hip_y,hip_z,proxy_x,proxy_y,proxy_z,fx,fy,fz,contact,primitive_kind,primitive_id,"
                  "iterations,query_ns\n",
                  0),
      0u);
  EXPECT_EQ(std::count(trace.begin(), trace.end(), '\n'), 302);
}

TEST_F(Cli, RunHoldsTheRealTimeLoopForHalfASecond) {
  test::write_text_file(dir_.file("t.csv"), "t_ms,x,y,z\n0,0,0,1.3\n200,0,0,0.95\n400,0,0,1.3\n");
  const RunResult r =
      run_tangible("run " + mesh_path_ + " --device sim:" + dir_.file("t.csv") + " --seconds 0.5 --json", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"ticks", "rate_hz", "tick_ns", "late_100us", "late_1ms", "lost_trace_samples", "contact_ticks", "pop_throughs"})
    EXPECT_TRUE(j.contains(key)) << key;
  // The deadlines are absolute: the loop holds 1 kHz, and on a loaded machine (a sanitizer
  // build beside a benchmark: 994 Hz) gives up, and counts, the whole periods it overran.
  const double ticks = j["ticks"].get<double>(), skipped = j["skipped_deadlines"].get<double>();
  ASSERT_GT(ticks, 400);
  EXPECT_NEAR(j["rate_hz"].get<double>() * (ticks - 1 + skipped) / (ticks - 1), 1000.0, 5.0) << skipped << " skipped";
  // The loop's own work fits the period many times over (a few us a tick, tens under ASan);
  // what it skipped is the machine's: one stall of a shared CI guest cost 16 periods, so up
  // to 50 ms of stall in the half second passes.
  EXPECT_LT(j["tick_ns"]["p50"].get<double>(), 200e3);
  EXPECT_LE(skipped, 0.1 * ticks);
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
  for (const char* key : {"id", "name", "points", "median_px", "p95_px"})
    EXPECT_TRUE(j["views"][0].contains(key)) << key;

  // The views turned upright (the default) and as stored give the same figures.
  const RunResult stored =
      run_tangible("check-alignment " + (test::shared_data() / "monstree").string() + " --no-upright --json", dir);
  ASSERT_EQ(stored.exit_code, 0) << stored.err;
  const auto s = nlohmann::json::parse(stored.out);
  for (const char* key : {"mean_px", "median_px", "p95_px", "max_px"})
    EXPECT_NEAR(s[key].get<double>(), j[key].get<double>(), 1e-9) << key;
  EXPECT_EQ(s["points"], j["points"]);
  for (std::size_t v = 0; v < j["views"].size(); ++v)
    EXPECT_NEAR(s["views"][v]["median_px"].get<double>(), j["views"][v]["median_px"].get<double>(), 1e-9) << v;
}

TEST(CliScene, CheckAlignmentOnTheColmapModelMatchesColmapsOwnError) {
  TANGIBLE_REQUIRE_SHARED("monstree/colmap/images.txt");
  test::TempDir dir;
  const RunResult r =
      run_tangible("check-alignment " + (test::shared_data() / "monstree/colmap").string() + " --json", dir);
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
  std::uint32_t turned = 0;
  for (const auto& v : j["views"]) {
    EXPECT_EQ(v["upright_turns"].get<int>(), v["exif_orientation"].get<int>() == 6 ? 1 : 0) << v["name"];
    turned += v["upright_turns"].get<int>() == 1 && v["width"].get<int>() == 1512 ? 1 : 0;
  }
  EXPECT_EQ(turned, 19u);
  const RunResult text = run_tangible("info " + (test::shared_data() / "monstree").string(), dir);
  EXPECT_NE(text.out.find("EXIF orientation 6: shown turned 90 degrees clockwise (upright)"), std::string::npos)
      << text.out;
  const RunResult stored = run_tangible("info " + (test::shared_data() / "monstree").string() + " --no-upright", dir);
  EXPECT_NE(stored.out.find("EXIF orientation 6: shown as stored (--no-upright)"), std::string::npos) << stored.out;
}

TEST(CliScene, ProjectWritesPixelsAndRejectsBadPoints) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  test::TempDir dir;
  const std::string scene = (test::shared_data() / "monstree").string();
  test::write_text_file(dir.file("p.csv"), "x,y,z\n0.5,-1.0,9.0\n");
  const RunResult ok =
      run_tangible("project " + scene + " --view 5 --points " + dir.file("p.csv") + " --out " + dir.file("q.csv"), dir);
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
  const RunResult r = run_tangible("run " + (test::shared_data() / "monstree").string() +
                                       " --device sim:" + dir.file("press.csv") + " --view 0 --seconds 1 --json",
                                   dir);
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
  const RunResult r =
      run_tangible("run " + (test::shared_data() / "monstree").string() + " --device sim:" + dir.file("press.csv") +
                       " --view IMG_1025 --haptics view --seconds 1 --json",
                   dir);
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
  const RunResult r = run_tangible("run " + (test::shared_data() / "monstree").string() +
                                       " --device sim:" + dir.file("press.csv") + " --view 99 --seconds 1 --json",
                                   dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("--view 99"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

// A sim device ends with its script: without --seconds the run stops there, and does not
// tell the user to press Ctrl-C.
TEST_F(Cli, RunOnASimScriptStopsWhenTheScriptEnds) {
  test::write_text_file(dir_.file("t.csv"), "t_ms,x,y,z\n0,0,0,1.3\n300,0,0,1.3\n");
  const RunResult r =
      run_tangible("run " + mesh_path_ + " --device sim:" + dir_.file("t.csv") + " --no-realtime", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("tangible: running sim\n"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("Ctrl-C"), std::string::npos) << r.err;
  const RunResult j =
      run_tangible("run " + mesh_path_ + " --device sim:" + dir_.file("t.csv") + " --no-realtime --json", dir_);
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const auto summary = nlohmann::json::parse(j.out);
  EXPECT_GE(summary["ticks"].get<int>(), 300);
  EXPECT_LT(summary["seconds"].get<double>(), 30.0);
}

// A UDP port nothing else uses now: bound to port 0, the kernel's choice, then let go.
int free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return -1;
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof(address);
  int port = -1;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0)
    port = ntohs(address.sin_port);
  ::close(fd);
  return port;
}

// A network device that never heard from its sender fails the run with one line that says
// what should have been sending, and where to.
TEST_F(Cli, RunOnUdpWithoutASenderExitsTwoAndNamesTheBridge) {
  const int port = free_udp_port();
  ASSERT_GT(port, 0);
  const std::string p = std::to_string(port);
  const RunResult r =
      run_tangible("run " + mesh_path_ + " --device udp:" + p + " --seconds 0.3 --no-realtime --json", dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_EQ(r.err.rfind("tangible: udp:" + p + ": no state packet arrived in ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(" s: is the bridge (or tangible-device-sim --port " + p +
                       ") running and sending to 127.0.0.1:" + p + "?\n"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

// Results on stdout, diagnostics on stderr: `tangible info MESH | grep faces` finds the line.
TEST_F(Cli, InfoPrintsItsResultOnStdout) {
  const RunResult r = run_tangible("info " + mesh_path_, dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(std::to_string(faces_) + " faces"), std::string::npos) << r.out;
  EXPECT_EQ(r.err, "");
}

TEST_F(Cli, EveryHelpShowsDefaultsAndAnExample) {
  for (const char* verb :
       {"info", "prep", "make-mesh", "project", "check-alignment", "replay", "run", "render", "view", "make-sample"}) {
    const RunResult r = run_tangible(std::string(verb) + " --help", dir_);
    ASSERT_EQ(r.exit_code, 0) << verb;
    EXPECT_NE(r.out.find("Example: tangible " + std::string(verb)), std::string::npos) << verb << ":\n" << r.out;
  }
  const RunResult prep = run_tangible("prep --help", dir_);
  EXPECT_NE(prep.out.find("--max-hole-edges UINT:UINT in [0 - 1048576]=32"), std::string::npos) << prep.out;
  EXPECT_NE(prep.out.find("-o,--out"), std::string::npos) << prep.out;
}

TEST_F(Cli, MakeMeshRefusesToOverwriteWithoutForce) {
  const RunResult r = run_tangible("make-mesh " + mesh_path_ + " --subdivisions 1", dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "tangible: " + mesh_path_ + ": already exists; choose another name or add --force to overwrite it\n");
  EXPECT_EQ(read_mesh(mesh_path_)->face_count(), faces_);  // untouched
  const RunResult forced = run_tangible("make-mesh " + mesh_path_ + " --subdivisions 1 --force", dir_);
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_EQ(read_mesh(mesh_path_)->face_count(), 80u);
}

// A session that could not write its trace fails before it starts, not after it ran.
TEST_F(Cli, RunChecksTheTraceFolderBeforeTheSession) {
  test::write_text_file(dir_.file("long.csv"), "t_ms,x,y,z\n0,0,0,1.3\n20000,0,0,1.3\n");
  const auto start = std::chrono::steady_clock::now();
  const RunResult r = run_tangible("run " + mesh_path_ + " --device sim:" + dir_.file("long.csv") +
                                       " --no-realtime --trace /nonexistent-folder/t.csv",
                                   dir_);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "tangible: /nonexistent-folder/t.csv: --trace: the folder /nonexistent-folder does not exist\n");
  EXPECT_LT(seconds, 10.0);  // the 20 s script never ran
  const RunResult folder = run_tangible(
      "replay " + mesh_path_ + " --trajectory " + dir_.file("long.csv") + " --out " + dir_.path().string(), dir_);
  EXPECT_EQ(folder.exit_code, 2);
  EXPECT_NE(folder.err.find("--out: is a folder; give a file name"), std::string::npos) << folder.err;
}

TEST_F(Cli, ATrajectoryInSecondsIsWarned) {
  std::string csv = "t_ms,x,y,z\n";
  for (int i = 0; i <= 500; ++i) csv += std::to_string(i * 0.001) + ",0,0,1.3\n";  // 0.5 s written in seconds
  test::write_text_file(dir_.file("seconds.csv"), csv);
  const RunResult r = run_tangible(
      "replay " + mesh_path_ + " --trajectory " + dir_.file("seconds.csv") + " --out " + dir_.file("trace.csv"), dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("tangible: warning: " + dir_.file("seconds.csv") + ": the times look like seconds: 501 samples"),
            std::string::npos)
      << r.err;
}

// Progress redrawn with '\r' belongs to a terminal; a log gets whole lines.
TEST_F(Cli, MakeSampleProgressInALogHasNoCarriageReturn) {
  const RunResult r =
      run_tangible("make-sample " + dir_.file("tiny") + " --triangles 4000 --views-per-row 2 --size 64x48", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("photos: 6/6\n"), std::string::npos) << r.err;
}

// The stand-in DHD library (tests/devices/fake_dhd.cpp) presses its stylus in for about a second.
TEST_F(Cli, RealThreadRunThroughTheDhdStandIn) {
  const RunResult r = run_tangible("run " + mesh_path_ + " --device dhd --seconds 1 --json", dir_,
                                   std::string("TANGIBLE_DHD_LIBRARY=") + TANGIBLE_FAKE_DHD_PATH);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["device"]["name"], "dhd");
  EXPECT_GT(j["ticks"].get<double>(), 800);
  EXPECT_EQ(j["pop_throughs"].get<int>(), 0);
  const RunResult absent = run_tangible("run " + mesh_path_ + " --device dhd --seconds 1", dir_,
                                        "TANGIBLE_DHD_LIBRARY=/nonexistent/libdhd.so");
  EXPECT_EQ(absent.exit_code, 2);
  EXPECT_NE(absent.err.find("dhd: "), std::string::npos) << absent.err;
  EXPECT_NE(absent.err.find("Force Dimension SDK"), std::string::npos) << absent.err;
}

TEST_F(Cli, WorkspaceAndForceFlagsAreCheckedAndNeedAScene) {
  test::write_text_file(dir_.file("t.csv"), "t_ms,x,y,z\n0,0,0,1.3\n100,0,0,1.3\n");
  const RunResult bad =
      run_tangible("run " + mesh_path_ + " --device sim:" + dir_.file("t.csv") + " --workspace 10x20", dir_);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--workspace needs a scene folder"), std::string::npos) << bad.err;
  const RunResult force = run_tangible(
      "run " + mesh_path_ + " --device sim:" + dir_.file("t.csv") + " --stiffness 0.25 --max-force 1.5 --json", dir_);
  ASSERT_EQ(force.exit_code, 0) << force.err;
  const auto j = nlohmann::json::parse(force.out);
  EXPECT_FLOAT_EQ(j["stiffness_N_per_mm"].get<float>(), 0.25f);
  EXPECT_FLOAT_EQ(j["max_force_N"].get<float>(), 1.5f);
  EXPECT_EQ(
      run_tangible("run " + mesh_path_ + " --device sim:" + dir_.file("t.csv") + " --stiffness 0", dir_).exit_code, 2);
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

// A small sample scene (make-sample: 3 rows of 4 photos at 320x240), a trace of the sim device
// on its first view (a press onto the plinth's top and a slide across it, as scripts/demo does),
// and that trace rendered as a 6-frame sequence and as one plain frame: made once, shared.
class CliSample : public ::testing::Test {
 protected:
  static constexpr int kFrames = 6;
  static constexpr std::uint32_t kWidth = 320, kHeight = 240;

  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>();
    scene_ = dir_->file("sample");
    trace_ = dir_->file("trace.csv");
    make_ = run_tangible("make-sample " + scene_ + " --triangles 50000 --views-per-row 4 --size 320x240 --json", *dir_);
    if (make_.exit_code != 0) return;
    test::write_text_file(dir_->file("t.csv"), "t_ms,dx_mm,dy_mm,dz_mm\n0,-8,-7,34\n400,-8,-7,10\n1200,8,-7,10\n");
    run_ = run_tangible("run " + scene_ + " --device sim:" + dir_->file("t.csv") + " --trace " + trace_ + " --json",
                        *dir_);
    if (run_.exit_code != 0) return;
    sequence_ = run_tangible("render " + scene_ + " --trace " + trace_ + " --sequence " + std::to_string(kFrames) +
                                 " --out " + dir_->file("frames") + " --json",
                             *dir_);
    plain_ = run_tangible("render " + scene_ + " --trace " + trace_ + " --out " + dir_->file("plain.png"), *dir_);
  }
  static void TearDownTestSuite() { dir_.reset(); }

  void SetUp() override {
    ASSERT_EQ(make_.exit_code, 0) << make_.err;
    ASSERT_EQ(run_.exit_code, 0) << run_.err;
    ASSERT_GT(nlohmann::json::parse(run_.out)["contact_ticks"].get<int>(), 0) << "the trajectory misses the sample";
    ASSERT_EQ(sequence_.exit_code, 0) << sequence_.err;
    ASSERT_EQ(plain_.exit_code, 0) << plain_.err;
  }

  static std::string frame(int k) { return dir_->file("frames/frame-000" + std::to_string(k) + ".png"); }

  static inline std::unique_ptr<test::TempDir> dir_;
  static inline std::string scene_, trace_;
  static inline RunResult make_, run_, sequence_, plain_;
};

TEST_F(CliSample, RenderSequenceWritesOnePngOfTheFrameSizePerFrame) {
  const auto j = nlohmann::json::parse(sequence_.out);
  ASSERT_EQ(j["files"].size(), static_cast<std::size_t>(kFrames));
  for (int k = 0; k < kFrames; ++k) {
    EXPECT_EQ(j["files"][static_cast<std::size_t>(k)].get<std::string>(), frame(k));
    Expected<Image> image = read_image(frame(k));
    ASSERT_TRUE(image.has_value()) << image.error().message();
    EXPECT_EQ(image->width, kWidth);
    EXPECT_EQ(image->height, kHeight);
  }
  EXPECT_FALSE(std::filesystem::exists(frame(kFrames)));
  EXPECT_EQ(j["depth_passes"].get<int>(), 1);  // one view, one zoom: the depth pass is shared
}

TEST_F(CliSample, RenderSequenceFramesCoverTheTraceInEvenSteps) {
  const auto j = nlohmann::json::parse(sequence_.out);
  const std::string trace = test::read_text_file(trace_);
  const auto rows = static_cast<std::size_t>(std::count(trace.begin(), trace.end(), '\n') - 1);
  ASSERT_EQ(j["frames"].size(), static_cast<std::size_t>(kFrames));
  EXPECT_EQ(j["frames"][0]["rows"].get<std::size_t>(), 1u);
  EXPECT_EQ(j["frames"][kFrames - 1]["rows"].get<std::size_t>(), rows);
  const double t0 = j["frames"][0]["t_ms"].get<double>(), t1 = j["frames"][kFrames - 1]["t_ms"].get<double>();
  for (int k = 1; k < kFrames; ++k) {
    const auto& f = j["frames"][static_cast<std::size_t>(k)];
    EXPECT_NEAR(f["t_ms"].get<double>(), t0 + (t1 - t0) * k / (kFrames - 1), 1e-6) << k;
    EXPECT_GT(f["rows"].get<std::size_t>(), j["frames"][static_cast<std::size_t>(k - 1)]["rows"].get<std::size_t>())
        << k;
  }
}

TEST_F(CliSample, RenderSequenceLastFrameIsThePlainRenderOfTheWholeTrace) {
  Expected<Image> last = read_image(frame(kFrames - 1));
  Expected<Image> plain = read_image(dir_->file("plain.png"));
  ASSERT_TRUE(last.has_value() && plain.has_value());
  ASSERT_EQ(last->width, plain->width);
  ASSERT_EQ(last->height, plain->height);
  EXPECT_TRUE(last->pixels == plain->pixels);
}

TEST_F(CliSample, RenderSequenceFirstFrameDiffersFromTheLast) {
  Expected<Image> first = read_image(frame(0));
  Expected<Image> last = read_image(frame(kFrames - 1));
  ASSERT_TRUE(first.has_value() && last.has_value());
  ASSERT_EQ(first->pixels.size(), last->pixels.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < first->pixels.size(); i += 4)
    differing += first->pixels[i] != last->pixels[i] || first->pixels[i + 1] != last->pixels[i + 1] ||
                 first->pixels[i + 2] != last->pixels[i + 2];
  EXPECT_GT(differing, 20u);  // the cursor moved and the trace markers appeared
}

TEST_F(CliSample, RenderSequenceNamesFilesByAPrintfPattern) {
  const std::string pattern = dir_->file("named/f-%03d.png");
  const RunResult r = run_tangible(
      "render " + scene_ + " --trace " + trace_ + " --sequence 2 --out " + pattern + " --size 64x48 --json", *dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["files"].size(), 2u);
  EXPECT_EQ(j["files"][1].get<std::string>(), dir_->file("named/f-001.png"));
  EXPECT_TRUE(std::filesystem::exists(dir_->file("named/f-000.png")));
  EXPECT_TRUE(std::filesystem::exists(dir_->file("named/f-001.png")));
}

TEST_F(CliSample, RenderSequenceWithABadFrameCountExitsTwoWithOneLine) {
  for (const char* n : {"0", "100001", "-3"}) {
    const RunResult r = run_tangible(
        "render " + scene_ + " --trace " + trace_ + " --sequence " + n + " --out " + dir_->file("bad-frames"), *dir_);
    EXPECT_EQ(r.exit_code, 2) << n;
    EXPECT_TRUE(r.out.empty()) << n;
    EXPECT_NE(r.err.find("--sequence"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir_->file("bad-frames")));
}

TEST_F(CliSample, MakeSampleIntoAnExistingFolderExitsTwo) {
  const RunResult r = run_tangible("make-sample " + scene_ + " --triangles 2000", *dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("already exists"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

// The counts make-sample reports are those of the files it wrote and those prep then finds.
// The sample has no depth maps: its relief comes from the mesh and the fill, and makes every
// photo tangible, where the mesh covers a few per cent of it.
TEST_F(CliSample, InfoTangibleGivesEveryViewsShareOfThePhoto) {
  const RunResult r = run_tangible("info " + scene_ + " --tangible --json", *dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto views = nlohmann::json::parse(r.out)["views"];
  ASSERT_EQ(views.size(), 12u);
  for (const auto& v : views) {
    const auto& t = v["tangible"];
    EXPECT_GT(t["mesh"].get<double>(), 0.01) << v["name"];
    EXPECT_LT(t["mesh"].get<double>(), 0.5) << v["name"];
    EXPECT_EQ(t["with_depth_map"].get<double>(), t["mesh"].get<double>()) << "no depth maps in the sample";
    EXPECT_GE(t["with_relief"].get<double>(), 0.99) << v["name"];
  }
  const RunResult text = run_tangible("info " + scene_ + " --tangible", *dir_);
  EXPECT_NE(text.out.find("with the relief"), std::string::npos) << text.out;
  const RunResult mesh = run_tangible("info " + scene_ + "/surface-sample.ply --tangible", *dir_);
  EXPECT_EQ(mesh.exit_code, 2);
  EXPECT_EQ(std::count(mesh.err.begin(), mesh.err.end(), '\n'), 1) << mesh.err;
}

// A press at the box's corner, beside the sample's object: with --haptics view and the relief
// it meets the background; with the mesh alone it goes through to the back of the box.
TEST_F(CliSample, APressBesideTheObjectMeetsTheReliefWithHapticsView) {
  test::write_text_file(dir_->file("corner.csv"),
                        "t_ms,dx_mm,dy_mm,dz_mm\n0,-70,-50,34\n600,-70,-50,-34\n1200,-70,-50,-34\n");
  const std::string run = "run " + scene_ + " --device sim:" + dir_->file("corner.csv") + " --json";
  const RunResult relief = run_tangible(run + " --haptics view", *dir_);
  ASSERT_EQ(relief.exit_code, 0) << relief.err;
  const auto j = nlohmann::json::parse(relief.out);
  EXPECT_EQ(j["relief"], "fill");
  EXPECT_GT(j["relief_faces"].get<std::uint32_t>(), 100000u);
  EXPECT_GT(j["model_faces"].get<std::uint32_t>(), j["relief_faces"].get<std::uint32_t>());
  EXPECT_NE(j["relief_cache"].get<std::string>().find(scene_ + "/.tangible/"), std::string::npos) << j["relief_cache"];
  EXPECT_GT(j["contact_ticks"].get<int>(), 50);
  EXPECT_EQ(j["pop_throughs"].get<int>(), 0);
  for (const char* alone : {" --haptics view --relief off", " --haptics full"}) {
    const RunResult r = run_tangible(run + alone, *dir_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["contact_ticks"].get<int>(), 0) << alone;
  }
  const RunResult full = run_tangible(run + " --haptics full --relief depth", *dir_);
  EXPECT_EQ(full.exit_code, 2);
  EXPECT_NE(full.err.find("--relief depth needs --haptics view"), std::string::npos) << full.err;
  EXPECT_EQ(std::count(full.err.begin(), full.err.end(), '\n'), 1) << full.err;
}

// render --relief-depth: the relief's depth as a grey image of its grid, and the photo's
// tangible shares in --json.
TEST_F(CliSample, RenderWritesTheReliefDepth) {
  const std::string out = dir_->file("relief-depth.png");
  const RunResult r = run_tangible(
      "render " + scene_ + " --out " + dir_->file("relief.png") + " --relief-depth " + out + " --tint --json", *dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["relief"], "fill");
  EXPECT_EQ(j["relief_depth"], out);
  EXPECT_GE(j["tangible_fraction"]["with_relief"].get<double>(), 0.99);
  EXPECT_LT(j["tangible_fraction"]["mesh"].get<double>(), 0.5);
  Expected<Image> depth = read_image(out);
  ASSERT_TRUE(depth) << depth.error().message();
  EXPECT_EQ(depth->width, kWidth);  // a 320 x 240 photo: the grid is the photo's size
  EXPECT_EQ(depth->height, kHeight);
  std::uint8_t lo = 255, hi = 0;
  for (std::size_t i = 0; i < depth->pixels.size(); i += 4)
    lo = std::min(lo, depth->pixels[i]), hi = std::max(hi, depth->pixels[i]);
  EXPECT_EQ(hi, 255);  // the nearest point
  EXPECT_GE(lo, 32);   // every pixel has depth (the fill)
  EXPECT_LT(lo, 64);   // and the farthest is dark
  const RunResult bad = run_tangible(
      "render " + scene_ + " --out " + dir_->file("x.png") + " --relief-depth " + dir_->file("no/such/dir/d.png"),
      *dir_);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--relief-depth"), std::string::npos) << bad.err;
  const RunResult off = run_tangible(
      "render " + scene_ + " --out " + dir_->file("x.png") + " --relief off --relief-depth " + dir_->file("d.png"),
      *dir_);
  EXPECT_EQ(off.exit_code, 2);
  EXPECT_NE(off.err.find("--relief-depth needs a relief"), std::string::npos) << off.err;
  EXPECT_FALSE(std::filesystem::exists(dir_->file("d.png")));
  const RunResult view = run_tangible("view " + scene_ + " --haptics full --relief depth --seconds 1", *dir_);
  EXPECT_EQ(view.exit_code, 2);
  EXPECT_NE(view.err.find("--relief depth needs --haptics view"), std::string::npos) << view.err;
}

TEST_F(CliSample, MakeSampleJsonHasTheGroundTruthCounts) {
  const auto truth = nlohmann::json::parse(make_.out);
  Expected<TriangleMesh> mesh = read_mesh(scene_ + "/" + truth["mesh"].get<std::string>());
  ASSERT_TRUE(mesh.has_value()) << mesh.error().message();
  EXPECT_EQ(truth["vertices"].get<std::uint32_t>(), mesh->vertex_count());
  EXPECT_EQ(truth["faces"].get<std::uint32_t>(), mesh->face_count());
  std::size_t view_folders = 0;
  for (const auto& e : std::filesystem::directory_iterator(scene_ + "/views")) view_folders += e.is_directory();
  EXPECT_EQ(truth["views"].get<std::size_t>(), 12u);
  EXPECT_EQ(view_folders, 12u);
  for (const char* key : {"duplicate_vertices", "zero_area_faces", "holes", "flipped_faces", "dense_faces"})
    EXPECT_GT(truth[key].get<std::uint32_t>(), 0u) << key;  // every defect is there

  const std::string mesh_path = scene_ + "/" + truth["mesh"].get<std::string>();
  const RunResult prep = run_tangible(
      "prep " + mesh_path + " -o " + dir_->file("sample.tgc") + " --json --quiet --max-hole-edges 0", *dir_);
  ASSERT_EQ(prep.exit_code, 0) << prep.err;
  const auto p = nlohmann::json::parse(prep.out);
  EXPECT_EQ(p["duplicate_vertices"], truth["duplicate_vertices"]);
  EXPECT_EQ(p["faces_removed_zero_area"], truth["zero_area_faces"]);
  EXPECT_EQ(p["vertices"], truth["clean_vertices"]);
  EXPECT_EQ(p["faces"], truth["clean_faces"]);
  EXPECT_EQ(p["boundary_edges"], truth["boundary_edges"]);
  EXPECT_EQ(p["inconsistent_orientation_edges"], truth["inconsistent_edges"]);
  EXPECT_EQ(p["holes_filled"], 0);

  // By default every hole (the removed 1-ring of a vertex) is closed by a fan, one face per loop edge.
  const RunResult filled = run_tangible("prep " + mesh_path + " --json --quiet", *dir_);
  ASSERT_EQ(filled.exit_code, 0) << filled.err;
  const auto f = nlohmann::json::parse(filled.out);
  EXPECT_EQ(f["holes_filled"], truth["holes"]);
  EXPECT_EQ(f["faces_added_filling_holes"], truth["boundary_edges"]);
  EXPECT_EQ(f["boundary_edges"], 0);
  EXPECT_EQ(f["faces"].get<std::uint32_t>(),
            truth["clean_faces"].get<std::uint32_t>() + truth["boundary_edges"].get<std::uint32_t>());
}

}  // namespace
}  // namespace tangible

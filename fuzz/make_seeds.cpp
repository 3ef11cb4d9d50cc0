// Writes the seed corpus of every fuzz target into OUT/<target>/, made with the project's own
// writers where it has one (write_ply, the COLMAP binary encoders, format_trajectory_csv,
// udp::encode, save_cache) and small hand-written files in the documented formats elsewhere.
// Usage: tangible_fuzz_seeds OUT
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tangible/devices/udp_protocol.h"
#include "tangible/io/colmap_model.h"
#include "tangible/io/csv.h"
#include "tangible/io/mesh_file.h"
#include "tangible/io/mvei.h"
#include "tangible/mesh/generate.h"
#include "tangible/prep/cache.h"
#include "tangible/prep/haptic_model.h"

namespace fs = std::filesystem;

namespace {

bool put(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream out(dir / name, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return static_cast<bool>(out);
}

std::string read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A selector byte (which file the target parses) and the file's bytes.
std::string with_selector(char which, const std::string& bytes) { return std::string(1, which) + bytes; }

tangible::TriangleMesh small_mesh() { return tangible::make_noisy_sphere(1, 0.01f, 7); }

tangible::ColmapModel small_colmap() {
  using namespace tangible;
  ColmapModel m;
  m.cameras.push_back({1, CameraModel::kPinhole, 640, 480, {500, 510, 320, 240}});
  ColmapImage image;
  image.id = 1;
  image.q = {0.9, 0.1, 0.2, 0.3};
  image.t = Vec3d(0.5, -0.5, 4);
  image.camera_id = 1;
  image.name = "a.jpg";
  image.first_keypoint = 0;
  image.keypoint_count = 2;
  m.images.push_back(image);
  m.keypoints.push_back({2.5, 2, 1});
  m.keypoints.push_back({10, 0.5, kColmapNoPoint});
  ColmapPoint point;
  point.id = 1;
  point.xyz = Vec3d(0.1, 0.2, 5);
  point.rgb = {255, 128, 0};
  point.error = 0.75;
  point.first_track = 0;
  point.track_count = 1;
  m.points.push_back(point);
  m.tracks.push_back({1, 0});
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tangible;
  if (argc != 2) {
    std::fprintf(stderr, "usage: tangible_fuzz_seeds OUT\n");
    return 2;
  }
  const fs::path out = argv[1];
  bool ok = true;

  // PLY: binary (write_ply) and a small ASCII file.
  const fs::path ply_tmp = out / "sphere.ply.tmp";
  fs::create_directories(out);
  if (!write_ply(ply_tmp.string(), small_mesh())) return 1;
  ok &= put(out / "fuzz_ply", "sphere_binary.ply", read_all(ply_tmp));
  fs::remove(ply_tmp);
  ok &= put(out / "fuzz_ply", "quad_ascii.ply",
            "ply\nformat ascii 1.0\ncomment seed\nelement vertex 4\nproperty float x\nproperty float y\n"
            "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
            "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n4 0 1 2 3\n");

  // OBJ: positions, a quad, negative and slashed indices, a comment.
  ok &= put(out / "fuzz_obj", "quad.obj",
            "# seed\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvt 0 0\nf 1 2 3 4\nf -4/1/1 -3//1 -2\n");

  // MVE: selector 0 meta.ini, 1 synth_0.out, 2 prebundle.sfm.
  ok &= put(out / "fuzz_mve", "meta.ini",
            with_selector(0,
                          "# MVE view meta data is stored in INI-file syntax.\n"
                          "[camera]\nfocal_length = 0.8\npixel_aspect = 1\nprincipal_point = 0.5 0.5\n"
                          "radial_distortion = 0.01 -0.02\nrotation = 1 0 0 0 1 0 0 0 1\n"
                          "translation = 0.1 -0.2 3\n\n[view]\nid = 2\nname = IMG_2\n"));
  ok &= put(out / "fuzz_mve", "synth_0.out",
            with_selector(1,
                          "drews 1.0\n2 2\n0.8 0.01 -0.02\n1 0 0\n0 1 0\n0 0 1\n0 0 2\n"
                          "0 0 0\n0 0 0\n0 0 0\n0 0 0\n0 0 0\n0.5 -0.25 1\n10 20 30\n2 0 4 0 1 0 0\n"
                          "0 0 1\n255 0 7\n1 0 1 0\n"));
  {
    std::string s = "MVE_PREBUNDLE\n";
    const auto put32 = [&](std::int32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); };
    const float xy[4] = {0.1f, -0.2f, 0.3f, 0.4f};
    put32(2);
    put32(2);
    s.append(reinterpret_cast<const char*>(xy), sizeof xy);
    put32(2);
    s.append(6, '\x7f');
    put32(0);
    put32(0);
    put32(0);  // no pairwise matches
    ok &= put(out / "fuzz_mve", "prebundle.sfm", with_selector(2, s));
  }

  // COLMAP text: selector 0 cameras.txt, 1 images.txt, 2 points3D.txt.
  ok &= put(out / "fuzz_colmap_text", "cameras.txt",
            with_selector(0,
                          "# Camera list\n1 SIMPLE_RADIAL 4032 3024 3340.5 2016 1512 0.0069\n"
                          "2 OPENCV 640 480 500 510 320 240 0.1 -0.05 0.001 -0.002\n"
                          "3 PINHOLE 640 480 500 510 321 241\n4 SIMPLE_PINHOLE 640 480 500 320 240\n"
                          "5 RADIAL 640 480 500 320 240 0.1 0.01\n"));
  ok &= put(out / "fuzz_colmap_text", "images.txt",
            with_selector(1,
                          "# Image list\n7 0.9 0.1 0.2 0.3 0.5 -0.5 4 2 b.jpg\n-1 2.5 2 10 0.5 -1\n"
                          "3 1 0 0 0 0 0 5 1 a b.jpg\n\n"));
  ok &= put(out / "fuzz_colmap_text", "points3D.txt",
            with_selector(2, "# 3D point list\n1 0.1 0.2 5 255 128 0 0.75 7 0 3 1\n9 -0.1 0.3 6 1 2 3 1.5 7 1\n"));

  // COLMAP binary, from the project's encoders.
  const ColmapModel model = small_colmap();
  ok &= put(out / "fuzz_colmap_binary", "cameras.bin", with_selector(0, encode_colmap_cameras_binary(model)));
  ok &= put(out / "fuzz_colmap_binary", "images.bin", with_selector(1, encode_colmap_images_binary(model)));
  ok &= put(out / "fuzz_colmap_binary", "points3D.bin", with_selector(2, encode_colmap_points_binary(model)));

  // Trajectory CSV in both frames.
  Trajectory world;
  for (int i = 0; i < 4; ++i) {
    world.t_ms.push_back(2.0 * i);
    world.points.push_back(Vec3f(0.1f * static_cast<float>(i), -0.5f, 1.25f));
  }
  ok &= put(out / "fuzz_trajectory_csv", "world.csv", format_trajectory_csv(world));
  Trajectory device = world;
  device.frame = TrajectoryFrame::kDevice;
  ok &= put(out / "fuzz_trajectory_csv", "device.csv", format_trajectory_csv(device));
  ok &= put(out / "fuzz_trajectory_csv", "crlf.csv", "t_ms,x,y,z\r\n0, 1 ,2,3\r\n\r\n1,1.5e-3,-2,3\r\n");

  // UDP: one state and one force packet.
  std::array<std::uint8_t, udp::kPacketBytes> packet{};
  udp::Packet state;
  state.sequence = 41;
  state.timestamp_ns = 123456789;
  state.xyz = {1.5f, -2.0f, 30.0f};
  state.extra = 1;
  udp::encode(state, packet);
  ok &= put(out / "fuzz_udp_packet", "state.bin",
            std::string(reinterpret_cast<const char*>(packet.data()), packet.size()));
  udp::Packet force = state;
  force.type = udp::PacketType::kForce;
  force.extra = 40;
  udp::encode(force, packet);
  ok &= put(out / "fuzz_udp_packet", "force.bin",
            std::string(reinterpret_cast<const char*>(packet.data()), packet.size()));

  // MVEI: a 3x2 float depth map (header as MVE writes it), one pixel without depth.
  std::string mvei = "\x89MVE_IMAGE\n";
  for (const std::int32_t v : {3, 2, 1, static_cast<std::int32_t>(MveiType::kFloat)})
    mvei.append(reinterpret_cast<const char*>(&v), sizeof v);
  for (const float d : {1.5f, 2.0f, 0.0f, 2.5f, 3.0f, 3.25f}) mvei.append(reinterpret_cast<const char*>(&d), sizeof d);
  ok &= put(out / "fuzz_mvei", "depth.mvei", mvei);

  // Cache of the preprocessed small sphere (save_cache).
  const fs::path cache_tmp = out / "sphere.tgc.tmp";
  if (!save_cache(cache_tmp.string(), preprocess(small_mesh(), PrepOptions{}))) return 1;
  ok &= put(out / "fuzz_cache", "sphere.tgc", read_all(cache_tmp));
  fs::remove(cache_tmp);

  return ok ? 0 : 1;
}

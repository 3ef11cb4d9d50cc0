// COLMAP models: text and binary readers, the binary writer, hostile counts, and the Scene.
#include <cstring>
#include <filesystem>

#include <gtest/gtest.h>

#include "scene_fixtures.h"
#include "tangible/io/colmap_model.h"
#include "tangible/scene/scene.h"

namespace tangible {
namespace {

namespace fs = std::filesystem;

std::span<const std::byte> as_bytes(const std::string& s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}
bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

const char kCameras[] =
    "# Camera list with one line of data per camera:\n"
    "1 SIMPLE_RADIAL 4032 3024 3340.5 2016 1512 0.0069\n"
    "2 OPENCV 640 480 500 510 320 240 0.1 -0.05 0.001 -0.002\n"
    "3 PINHOLE 640 480 500 510 321 241\n"
    "4 SIMPLE_PINHOLE 640 480 500 320 240\n"
    "5 RADIAL 640 480 500 320 240 0.1 0.01\n";
const char kImages[] =
    "# Image list with two lines of data per image:\n"
    "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
    "7 0.9 0.1 0.2 0.3 0.5 -0.5 4 2 b.jpg\n"
    "-1 2.5 2 10 0.5 -1\n"
    "3 1 0 0 0 0 0 5 1 a b.jpg\n"
    "\n";
const char kPoints[] =
    "# 3D point list\n"
    "1 0.1 0.2 5 255 128 0 0.75 7 0 3 1\n"
    "9 -0.1 0.3 6 1 2 3 1.5 7 1\n";

ColmapModel parse_text_model() {
  ColmapModel m;
  EXPECT_TRUE(parse_colmap_cameras_text(kCameras, "cameras.txt", m));
  EXPECT_TRUE(parse_colmap_images_text(kImages, "images.txt", m));
  EXPECT_TRUE(parse_colmap_points_text(kPoints, "points3D.txt", m));
  return m;
}

TEST(ColmapText, ReadsCamerasOfEveryModel) {
  ColmapModel m = parse_text_model();
  ASSERT_EQ(m.cameras.size(), 5u);
  EXPECT_EQ(m.cameras[0].model, CameraModel::kSimpleRadial);
  EXPECT_EQ(m.cameras[1].model, CameraModel::kOpenCv);
  EXPECT_EQ(m.cameras[2].model, CameraModel::kPinhole);
  EXPECT_EQ(m.cameras[3].model, CameraModel::kSimplePinhole);
  EXPECT_EQ(m.cameras[4].model, CameraModel::kRadial);
  const Intrinsics opencv =
      colmap_intrinsics(m.cameras[1].model, m.cameras[1].width, m.cameras[1].height, m.cameras[1].params);
  EXPECT_EQ(opencv.fx, 500);
  EXPECT_EQ(opencv.fy, 510);
  EXPECT_EQ(opencv.distortion, (std::array<double, 4>{0.1, -0.05, 0.001, -0.002}));
  const Intrinsics simple = colmap_intrinsics(m.cameras[0].model, 4032, 3024, m.cameras[0].params);
  EXPECT_EQ(simple.fx, 3340.5);
  EXPECT_EQ(simple.fy, 3340.5);
  EXPECT_EQ(simple.distortion, (std::array<double, 4>{0.0069, 0, 0, 0}));
  const Intrinsics radial = colmap_intrinsics(m.cameras[4].model, 640, 480, m.cameras[4].params);
  EXPECT_EQ(radial.distortion, (std::array<double, 4>{0.1, 0.01, 0, 0}));
  const Intrinsics pinhole = colmap_intrinsics(m.cameras[2].model, 640, 480, m.cameras[2].params);
  EXPECT_EQ(pinhole.cx, 321);
  EXPECT_FALSE(pinhole.has_distortion());
}

TEST(ColmapText, ReadsImagesKeypointsAndTracks) {
  ColmapModel m = parse_text_model();
  ASSERT_EQ(m.images.size(), 2u);
  EXPECT_EQ(m.images[0].id, 7u);
  EXPECT_EQ(m.images[0].name, "b.jpg");
  EXPECT_EQ(m.images[0].keypoint_count, 2u);
  EXPECT_EQ(m.keypoints[0].x, -1);
  EXPECT_EQ(m.keypoints[0].point3d_id, 2u);
  EXPECT_EQ(m.keypoints[1].point3d_id, kColmapNoPoint);
  EXPECT_EQ(m.images[1].name, "a b.jpg");
  EXPECT_EQ(m.images[1].keypoint_count, 0u);
  ASSERT_EQ(m.points.size(), 2u);
  EXPECT_EQ(m.points[0].rgb[1], 128);
  EXPECT_EQ(m.points[0].error, 0.75);
  EXPECT_EQ(m.points[0].track_count, 2u);
  EXPECT_EQ(m.tracks[1].image_id, 3u);
  EXPECT_EQ(m.tracks[1].point2d_idx, 1u);
}

TEST(ColmapText, ReportsTooFewFieldsWithFileAndLine) {
  ColmapModel m;
  Status s = parse_colmap_images_text("# c\n7 0.9 0.1 0.2 0.3 0.5 -0.5 4 2\n\n", "images.txt", m);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().message(),
            "images.txt: line 2: expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, found 9 fields");
  s = parse_colmap_cameras_text("1 PINHOLE 640 480 500 510 320\n", "cameras.txt", m);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().message(), "cameras.txt: line 1: PINHOLE has 4 parameters, found 3");
  s = parse_colmap_cameras_text("1 FISHEYE 640 480 500 510 320\n", "cameras.txt", m);
  ASSERT_FALSE(s);
  EXPECT_TRUE(contains(s.error().message(), "camera model 'FISHEYE' is not one tangible reads")) << s.error().message();
  s = parse_colmap_points_text("1 0.1 0.2 5 255 128 0 0.75 7\n", "points3D.txt", m);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().message(),
            "points3D.txt: line 1: TRACK[] must be pairs IMAGE_ID POINT2D_IDX, found an odd number of fields");
  s = parse_colmap_points_text("1 0.1 0.2 zz 255 128 0 0.75\n", "points3D.txt", m);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().message(), "points3D.txt: line 1: XYZ: 'zz' is not a valid number");
}

TEST(ColmapBinary, RoundTripsThroughTheWriter) {
  const ColmapModel m = parse_text_model();
  ColmapModel back;
  ASSERT_TRUE(parse_colmap_cameras_binary(as_bytes(encode_colmap_cameras_binary(m)), "cameras.bin", back));
  ASSERT_TRUE(parse_colmap_images_binary(as_bytes(encode_colmap_images_binary(m)), "images.bin", back));
  ASSERT_TRUE(parse_colmap_points_binary(as_bytes(encode_colmap_points_binary(m)), "points3D.bin", back));
  ASSERT_EQ(back.cameras.size(), m.cameras.size());
  for (std::size_t i = 0; i < m.cameras.size(); ++i) {
    EXPECT_EQ(back.cameras[i].id, m.cameras[i].id);
    EXPECT_EQ(back.cameras[i].model, m.cameras[i].model);
    EXPECT_EQ(back.cameras[i].params, m.cameras[i].params);
  }
  ASSERT_EQ(back.images.size(), m.images.size());
  EXPECT_EQ(back.images[1].name, "a b.jpg");
  EXPECT_EQ(back.images[0].q, m.images[0].q);
  ASSERT_EQ(back.keypoints.size(), m.keypoints.size());
  EXPECT_EQ(back.keypoints[1].point3d_id, kColmapNoPoint);
  ASSERT_EQ(back.points.size(), m.points.size());
  EXPECT_EQ(back.points[1].xyz, m.points[1].xyz);
  EXPECT_EQ(back.tracks.size(), m.tracks.size());
}

// Hand-made bytes: a header count far beyond the file must fail before any allocation.
TEST(ColmapBinary, RejectsHostileCountsWithoutAllocating) {
  std::string bytes(8, '\0');
  const std::uint64_t huge = 0x4000000000000000ull;
  std::memcpy(bytes.data(), &huge, 8);
  ColmapModel m;
  Status s = parse_colmap_points_binary(as_bytes(bytes), "points3D.bin", m);
  ASSERT_FALSE(s);
  EXPECT_EQ(
      s.error().message(),
      "points3D.bin: byte 0: the file declares 4611686018427387904 points, more than its 0 remaining bytes can hold");
  // One image whose keypoint count is hostile.
  ColmapModel one;
  ASSERT_TRUE(parse_colmap_images_text("1 1 0 0 0 0 0 0 1 a.jpg\n1 2 -1\n", "images.txt", one));
  std::string image = encode_colmap_images_binary(one);
  const std::size_t count_at = 8 + 4 + 56 + 4 + 6;
  std::memcpy(image.data() + count_at, &huge, 8);
  s = parse_colmap_images_binary(as_bytes(image), "images.bin", m);
  ASSERT_FALSE(s);
  EXPECT_TRUE(contains(s.error().message(), "images.bin: byte 78: the file declares 4611686018427387904 keypoints"))
      << s.error().message();
}

TEST(ColmapBinary, EveryTruncatedPrefixIsAnError) {
  const ColmapModel m = parse_text_model();
  const std::string files[3] = {encode_colmap_cameras_binary(m), encode_colmap_images_binary(m),
                                encode_colmap_points_binary(m)};
  for (int f = 0; f < 3; ++f) {
    for (std::size_t n = 0; n < files[f].size(); ++n) {
      ColmapModel out;
      const std::string prefix = files[f].substr(0, n);
      const auto bytes = as_bytes(prefix);
      const Status s = f == 0   ? parse_colmap_cameras_binary(bytes, "x", out)
                       : f == 1 ? parse_colmap_images_binary(bytes, "x", out)
                                : parse_colmap_points_binary(bytes, "x", out);
      EXPECT_FALSE(s) << "file " << f << " prefix " << n;
    }
  }
}

TEST(ColmapBinary, RejectsUnknownModelIds) {
  ColmapModel m;
  ASSERT_TRUE(parse_colmap_cameras_text("1 PINHOLE 640 480 500 510 320 240\n", "cameras.txt", m));
  std::string bytes = encode_colmap_cameras_binary(m);
  const std::int32_t fisheye = 5;
  std::memcpy(bytes.data() + 12, &fisheye, 4);
  ColmapModel out;
  Status s = parse_colmap_cameras_binary(as_bytes(bytes), "cameras.bin", out);
  ASSERT_FALSE(s);
  EXPECT_TRUE(contains(s.error().message(), "cameras.bin: byte 8: camera model id 5")) << s.error().message();
}

TEST(ColmapScene, BuildsViewsByIdWithObservations) {
  const ColmapModel m = parse_text_model();
  SceneLoadOptions options;
  options.require_images = false;
  Expected<Scene> s = colmap_to_scene(m, "model", options);
  ASSERT_TRUE(s) << s.error().message();
  ASSERT_EQ(s->views.size(), 2u);
  EXPECT_EQ(s->views[0].id, 3u);  // sorted by image id
  EXPECT_EQ(s->views[1].id, 7u);
  EXPECT_EQ(s->views[1].camera.model, CameraModel::kOpenCv);
  const Eigen::Matrix3d r = Eigen::Quaterniond(0.9, 0.1, 0.2, 0.3).normalized().toRotationMatrix();
  EXPECT_LT((s->views[1].camera_R_world - r).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(s->views[1].camera_t_world, Vec3d(0.5, -0.5, 4));
  ASSERT_EQ(s->points.size(), 2u);
  ASSERT_EQ(s->points[0].observation_count, 1u);  // (7, 0); (3, 1) has no keypoint 1 -> warned
  EXPECT_EQ(s->observations[0].view, 1u);
  EXPECT_EQ(s->observations[0].x, -1);
  EXPECT_EQ(s->points[1].observation_count, 1u);
  EXPECT_DOUBLE_EQ(s->points[0].reported_error_px, 0.75);
  bool warned = false;
  for (const std::string& w : s->warnings) {
    warned |= contains(w, "refers to keypoint 1 of image 3");
    EXPECT_FALSE(contains(w, "photo")) << w;  // photos are optional here: no noise about them
  }
  EXPECT_TRUE(warned);
}

// A photo of the camera's shape at another size (smaller copies of the photos the model was
// made from) gets the camera scaled to it; one of another shape is skipped, saying why.
TEST(ColmapScene, ScalesTheCameraToASmallerCopyAndSkipsAPhotoOfAnotherShape) {
  test::TempDir dir;
  const ColmapModel m = parse_text_model();
  fs::create_directories(dir.path() / "sparse");
  fs::create_directories(dir.path() / "images");
  ASSERT_TRUE(write_colmap_binary((dir.path() / "sparse").string(), m));
  test::write_text_file((dir.path() / "images" / "b.jpg").string(), test::png_header(640, 480));
  Expected<Scene> s = load_scene(dir.path().string());  // finds sparse/, then images/ beside it
  ASSERT_TRUE(s) << s.error().message();
  ASSERT_EQ(s->views.size(), 1u);
  EXPECT_EQ(s->views[0].id, 7u);
  EXPECT_EQ(s->views[0].image_path, (dir.path() / "images" / "b.jpg").string());
  const Intrinsics full = s->views[0].camera;

  test::write_text_file((dir.path() / "images" / "b.jpg").string(), test::png_header(320, 240));
  s = load_scene(dir.path().string());
  ASSERT_TRUE(s) << s.error().message();
  const Intrinsics& half = s->views[0].camera;
  EXPECT_EQ(half.width, 320u);
  EXPECT_EQ(half.height, 240u);
  EXPECT_DOUBLE_EQ(half.fx, full.fx / 2);
  EXPECT_DOUBLE_EQ(half.cy, full.cy / 2);
  EXPECT_EQ(half.distortion, full.distortion);
  EXPECT_EQ(s->views[0].features_camera.width, 640u) << "observations stay in the model's pixels";
  bool said = false;
  for (const std::string& w : s->warnings) said |= contains(w, "the camera is scaled to the photo");
  EXPECT_TRUE(said);

  test::write_text_file((dir.path() / "images" / "b.jpg").string(), test::png_header(320, 200));
  s = load_scene(dir.path().string());
  ASSERT_FALSE(s);
  EXPECT_TRUE(contains(s.error().message(), "the photo is 320x200 but its camera is 640x480, another shape"))
      << s.error().message();
}

// A COLMAP workspace (sparse/0/, images/, dense/0/): each diagnostic names every place it
// looked, and the flag that fixes it.
TEST(ColmapScene, SaysWhereItLookedForPhotosAndTheMesh) {
  test::TempDir dir;
  const ColmapModel m = parse_text_model();
  const fs::path root = fs::absolute(dir.path()).lexically_normal();
  const fs::path model = root / "sparse" / "0";
  fs::create_directories(model);
  ASSERT_TRUE(write_colmap_binary(model.string(), m));
  Expected<Scene> s = load_scene(model.string());
  ASSERT_FALSE(s);
  const std::string looked = "no photo folder: looked for " + (model / "images").string() + ", " +
                             (root / "sparse" / "images").string() + " and " + (root / "images").string() +
                             "; give it with --images DIR";
  EXPECT_TRUE(contains(s.error().message(), looked)) << s.error().message();

  fs::create_directories(root / "images");
  test::write_text_file((root / "images" / "b.jpg").string(), test::png_header(640, 480));
  s = load_scene(model.string());
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_EQ(s->mesh_path, "");
  const std::string no_mesh =
      model.string() + ": no mesh: looked in " + model.string() + ", " + root.string() + " and " +
      (root / "dense" / "0").string() +
      " for a *-clean.ply, a surface-*.ply, a meshed-*.ply or a lone *.ply; give one with --mesh";
  bool said = false;
  for (const std::string& w : s->warnings) said |= w == no_mesh;
  EXPECT_TRUE(said) << (s->warnings.empty() ? "no warning" : s->warnings.back());

  fs::create_directories(root / "dense" / "0");
  test::write_text_file((root / "dense" / "0" / "meshed-poisson.ply").string(), "ply\n");
  test::write_text_file((root / "dense" / "0" / "fused.ply").string(), "ply\n");  // COLMAP's points
  s = load_scene(model.string());
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_EQ(s->mesh_path, (root / "dense" / "0" / "meshed-poisson.ply").string());
}

TEST(ColmapScene, ReadsTheSharedTextModelAndRoundTripsItThroughBinary) {
  TANGIBLE_REQUIRE_SHARED("monstree/colmap/cameras.txt");
  const std::string folder = (test::shared_data() / "monstree" / "colmap").string();
  bool binary = true, points = false;
  Expected<ColmapModel> text = read_colmap_model(folder, &binary, &points);
  ASSERT_TRUE(text) << text.error().message();
  EXPECT_FALSE(binary);
  EXPECT_TRUE(points);
  ASSERT_EQ(text->cameras.size(), 1u);
  EXPECT_EQ(text->images.size(), 23u);
  EXPECT_EQ(text->points.size(), 13633u);
  test::TempDir dir;
  ASSERT_TRUE(write_colmap_binary(dir.path().string(), *text));
  Expected<ColmapModel> bin = read_colmap_model(dir.path().string(), &binary);
  ASSERT_TRUE(bin) << bin.error().message();
  EXPECT_TRUE(binary);
  ASSERT_EQ(bin->keypoints.size(), text->keypoints.size());
  ASSERT_EQ(bin->tracks.size(), text->tracks.size());
  for (std::size_t i = 0; i < text->keypoints.size(); ++i) {
    ASSERT_EQ(bin->keypoints[i].x, text->keypoints[i].x);
    ASSERT_EQ(bin->keypoints[i].point3d_id, text->keypoints[i].point3d_id);
  }
  for (std::size_t i = 0; i < text->points.size(); ++i) ASSERT_EQ(bin->points[i].xyz, text->points[i].xyz);
  for (std::size_t i = 0; i < text->images.size(); ++i) {
    EXPECT_EQ(bin->images[i].name, text->images[i].name);
    EXPECT_EQ(bin->images[i].t, text->images[i].t);
  }
}

}  // namespace
}  // namespace tangible

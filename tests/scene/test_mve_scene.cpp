// MVE scene folders: meta.ini, synth_0.out, prebundle.sfm, the mesh rule and bad views.
#include <cstring>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>

#include "scene_fixtures.h"
#include "tangible/io/image_info.h"
#include "tangible/io/ini_file.h"
#include "tangible/io/mve_scene.h"
#include "tangible/scene/scene.h"

namespace tangible {
namespace {

namespace fs = std::filesystem;
using test::mve_meta;

std::span<const std::byte> as_bytes(const std::string& s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

const Eigen::Matrix3d kR = test::rotation_about({0.2, 1, 0.1}, 0.3);
const Eigen::Vector3d kT(0.1, -0.2, 3.0);

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

TEST(IniFile, ReadsSectionsKeysAndLines) {
  Expected<IniFile> ini = IniFile::parse("# c\n[camera]\n  focal_length = 0.8 \n; x\n[view]\nname = IMG 1\n", "m.ini");
  ASSERT_TRUE(ini) << ini.error().message();
  ASSERT_NE(ini->find("camera", "focal_length"), nullptr);
  EXPECT_EQ(ini->find("camera", "focal_length")->text, "0.8");
  EXPECT_EQ(ini->find("camera", "focal_length")->line, 3u);
  EXPECT_EQ(*ini->string("view", "name"), "IMG 1");
  EXPECT_EQ(ini->find("view", "focal_length"), nullptr);
}

TEST(IniFile, RejectsALineWithoutEqualsNamingTheLine) {
  Expected<IniFile> ini = IniFile::parse("[camera]\nfocal_length 0.8\n", "m.ini");
  ASSERT_FALSE(ini);
  EXPECT_EQ(ini.error().message(), "m.ini: line 2: expected 'key = value', found 'focal_length 0.8'");
}

TEST(IniFile, NumbersReportCountAndNonNumbersWithTheLine) {
  Expected<IniFile> ini = IniFile::parse("[camera]\nrotation = 1 0 0 0 1 0 0 0\nfocal_length = 0.8x\n", "m.ini");
  ASSERT_TRUE(ini);
  Expected<std::vector<double>> r = ini->numbers("camera", "rotation", 9);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message(), "m.ini: line 2: [camera] rotation: expected 9 numbers, found 8");
  Expected<double> f = ini->number("camera", "focal_length");
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().message(), "m.ini: line 3: [camera] focal_length: '0.8x' is not a finite number");
  Expected<double> missing = ini->number("camera", "pixel_aspect");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().message(), "m.ini: missing key 'pixel_aspect' in [camera]");
}

TEST(MveMeta, ParsesEveryKey) {
  Expected<MveViewMeta> m = parse_mve_meta(mve_meta(7, "IMG_7", 0.8, kR, kT, 0.05, -0.08, 1.0, 0.49, 0.51), "meta.ini");
  ASSERT_TRUE(m) << m.error().message();
  EXPECT_EQ(m->id, 7u);
  EXPECT_EQ(m->name, "IMG_7");
  EXPECT_DOUBLE_EQ(m->focal_length, 0.8);
  EXPECT_DOUBLE_EQ(m->principal_x, 0.49);
  EXPECT_DOUBLE_EQ(m->principal_y, 0.51);
  EXPECT_DOUBLE_EQ(m->k1, 0.05);
  EXPECT_DOUBLE_EQ(m->k2, -0.08);
  EXPECT_LT((m->rotation - kR).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((m->translation - kT).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(MveMeta, RejectsARotationThatIsNotOne) {
  Eigen::Matrix3d scaled = 1.1 * kR;
  Expected<MveViewMeta> m = parse_mve_meta(mve_meta(0, "a", 0.8, scaled, kT), "meta.ini");
  ASSERT_FALSE(m);
  EXPECT_TRUE(contains(m.error().message(), "meta.ini: line 8: [camera] rotation is not a rotation"))
      << m.error().message();
  Eigen::Matrix3d mirrored = kR;
  mirrored.row(2) *= -1;  // orthonormal but det = -1
  m = parse_mve_meta(mve_meta(0, "a", 0.8, mirrored, kT), "meta.ini");
  ASSERT_FALSE(m);
  EXPECT_TRUE(contains(m.error().message(), "det R = -1")) << m.error().message();
}

TEST(MveMeta, UnregisteredViewNeedsOnlyTheFocalLength) {
  Expected<MveViewMeta> m = parse_mve_meta("[camera]\nfocal_length = 0\n[view]\nid = 3\nname = x\n", "meta.ini");
  ASSERT_TRUE(m) << m.error().message();
  EXPECT_EQ(m->focal_length, 0.0);
}

TEST(MveMeta, EveryPrefixWithoutTheLastKeyIsAnError) {
  const std::string text = mve_meta(2, "IMG_2", 0.8, kR, kT);
  const std::size_t last = text.find("name = ") + 7;  // [view] name is the last key
  for (std::size_t n = 0; n < last; ++n) EXPECT_FALSE(parse_mve_meta(text.substr(0, n), "meta.ini")) << "prefix " << n;
  EXPECT_TRUE(parse_mve_meta(text, "meta.ini"));
}

TEST(MveCalibration, FollowsMveRuleForLandscapeAndPortrait) {
  MveViewMeta m;
  m.focal_length = 0.8;
  m.pixel_aspect = 1.25;
  m.principal_x = 0.5;
  m.principal_y = 0.25;
  const Intrinsics land = calibrate_mve_view(m, 2016, 1512);
  EXPECT_DOUBLE_EQ(land.fx, 0.8 * 2016);
  EXPECT_DOUBLE_EQ(land.fy, 0.8 * 2016 * 1.25);
  EXPECT_DOUBLE_EQ(land.cx, 1008);
  EXPECT_DOUBLE_EQ(land.cy, 378);
  m.pixel_aspect = 1;
  const Intrinsics portrait = calibrate_mve_view(m, 1512, 2016);
  EXPECT_DOUBLE_EQ(portrait.fy, 0.8 * 2016);
  EXPECT_DOUBLE_EQ(portrait.fx, 0.8 * 2016);
  EXPECT_DOUBLE_EQ(portrait.cy, 504);
}

const char kBundle[] =
    "drews 1.0\n"
    "2 2\n"
    "0.8 0.01 -0.02\n1 0 0\n0 1 0\n0 0 1\n0 0 2\n"
    "0 0 0\n0 0 0\n0 0 0\n0 0 0\n0 0 0\n"
    "0.5 -0.25 1\n10 20 30\n2 0 4 0 1 0 0\n"
    "0 0 1\n255 0 7\n1 0 1 0\n";

TEST(MveBundle, ParsesCamerasPointsAndViewLists) {
  Expected<MveBundle> b = parse_mve_bundle(kBundle, "synth_0.out");
  ASSERT_TRUE(b) << b.error().message();
  ASSERT_EQ(b->cameras.size(), 2u);
  EXPECT_DOUBLE_EQ(b->cameras[0].focal_length, 0.8);
  EXPECT_DOUBLE_EQ(b->cameras[0].k2, -0.02);
  EXPECT_DOUBLE_EQ(b->cameras[0].translation.z(), 2);
  EXPECT_EQ(b->cameras[1].focal_length, 0.0);
  ASSERT_EQ(b->point_count(), 2u);
  EXPECT_DOUBLE_EQ(b->positions[0].y(), -0.25);
  EXPECT_EQ(b->colors[1][0], 255);
  ASSERT_EQ(b->reference_offsets, (std::vector<std::uint32_t>{0, 2, 3}));
  EXPECT_EQ(b->references[0].view, 0u);
  EXPECT_EQ(b->references[0].feature, 4u);
  EXPECT_EQ(b->references[1].view, 1u);
  EXPECT_EQ(b->references[2].feature, 1u);
}

TEST(MveBundle, RejectsAViewOutOfRangeNamingTheLine) {
  std::string text = kBundle;
  text.replace(text.find("2 0 4 0 1 0 0"), 13, "2 0 4 0 5 0 0");
  Expected<MveBundle> b = parse_mve_bundle(text, "synth_0.out");
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().message(), "synth_0.out: line 15: view 5 is out of range (2 cameras)");
}

TEST(MveBundle, RejectsHugeCountsBeforeAllocating) {
  Expected<MveBundle> b = parse_mve_bundle("drews 1.0\n4000000000 4000000000\n", "synth_0.out");
  ASSERT_FALSE(b);
  EXPECT_TRUE(contains(b.error().message(), "more than the file can hold")) << b.error().message();
}

TEST(MveBundle, EveryTruncatedPrefixIsAnError) {
  const std::string text = kBundle;
  // Cut before the last line's end: every shorter prefix misses a required line or field.
  for (std::size_t n = 0; n + 1 < text.size() - std::strlen("1 0 1 0\n") + 1; ++n) {
    Expected<MveBundle> b = parse_mve_bundle(text.substr(0, n), "synth_0.out");
    EXPECT_FALSE(b) << "prefix " << n;
  }
}

std::string prebundle_bytes(const std::vector<std::vector<float>>& views) {
  std::string s = "MVE_PREBUNDLE\n";
  const auto put32 = [&](std::int32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); };
  put32(static_cast<std::int32_t>(views.size()));
  for (const auto& v : views) {
    put32(static_cast<std::int32_t>(v.size() / 2));
    s.append(reinterpret_cast<const char*>(v.data()), v.size() * 4);
    put32(static_cast<std::int32_t>(v.size() / 2));
    s.append(3 * (v.size() / 2), '\x7f');
  }
  put32(0);  // no pairwise matches
  return s;
}

TEST(MvePrebundle, ReadsFeaturePositionsPerView) {
  const std::string bytes = prebundle_bytes({{0.1f, -0.2f, 0.3f, 0.4f}, {}, {-0.5f, 0.25f}});
  Expected<MvePrebundle> p = parse_mve_prebundle(as_bytes(bytes), "prebundle.sfm");
  ASSERT_TRUE(p) << p.error().message();
  ASSERT_EQ(p->view_count(), 3u);
  EXPECT_EQ(p->feature_count(0), 2u);
  EXPECT_EQ(p->feature_count(1), 0u);
  EXPECT_EQ(p->feature_count(2), 1u);
  EXPECT_EQ(p->positions[2 * (p->offsets[2])], -0.5f);
  EXPECT_EQ(p->positions[3], 0.4f);
}

TEST(MvePrebundle, RejectsHostileCountsAndTruncation) {
  std::string bytes = prebundle_bytes({{0.1f, -0.2f}});
  const std::int32_t huge = 0x7fffffff;
  std::string hostile = bytes;
  std::memcpy(hostile.data() + 18, &huge, 4);  // the first view's feature count
  Expected<MvePrebundle> p = parse_mve_prebundle(as_bytes(hostile), "prebundle.sfm");
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().message(),
            "prebundle.sfm: byte 18: view 0 declares 2147483647 features, more than the file holds");
  for (std::size_t n = 0; n + 4 < bytes.size(); ++n)  // the trailing match count is not read
    EXPECT_FALSE(parse_mve_prebundle(as_bytes(bytes.substr(0, n)), "prebundle.sfm")) << "prefix " << n;
}

TEST(ImageInfo, ReadsThePngHeaderSize) {
  Expected<ImageInfo> info = parse_image_info(as_bytes(test::png_header(640, 480)), "a.png");
  ASSERT_TRUE(info) << info.error().message();
  EXPECT_EQ(info->width, 640u);
  EXPECT_EQ(info->height, 480u);
  EXPECT_EQ(info->channels, 3u);
  Expected<ImageInfo> bad = parse_image_info(as_bytes("not an image at all"), "a.png");
  ASSERT_FALSE(bad);
  EXPECT_TRUE(contains(bad.error().message(), "a.png: not a readable PNG or JPEG image")) << bad.error().message();
}

// A folder with two good views, one unregistered, one with a broken meta.ini.
void write_small_scene(const fs::path& root) {
  test::write_mve_view(root, 0, mve_meta(0, "IMG_0", 0.8, kR, kT), 640, 480);
  test::write_mve_view(root, 1, mve_meta(1, "IMG_1", 0.9, test::rotation_about({0, 1, 0}, 0.2), kT), 640, 480);
  test::write_mve_view(root, 2, "[camera]\nfocal_length = 0\n[view]\nid = 2\nname = IMG_2\n", 640, 480, false);
  std::string broken = mve_meta(3, "IMG_3", 0.8, kR, kT);
  broken.replace(broken.find("translation = "), 14, "translation = x ");
  test::write_mve_view(root, 3, broken);
}

TEST(MveScene, LoadsGoodViewsAndWarnsAboutTheBadOne) {
  test::TempDir dir;
  write_small_scene(dir.path());
  Expected<Scene> s = load_mve_scene(dir.path().string(), {});
  ASSERT_TRUE(s) << s.error().message();
  ASSERT_EQ(s->views.size(), 3u);
  EXPECT_EQ(s->registered_view_count(), 2u);
  EXPECT_FALSE(s->views[2].registered);
  EXPECT_EQ(s->views[2].name, "IMG_2");
  const View& v = s->views[0];
  EXPECT_EQ(v.camera.width, 640u);
  EXPECT_DOUBLE_EQ(v.camera.fx, 0.8 * 640);
  EXPECT_DOUBLE_EQ(v.camera.cy, 240);
  EXPECT_FALSE(v.camera.has_distortion());  // undistorted photo
  EXPECT_EQ(v.features_camera.model, CameraModel::kRadial);
  EXPECT_DOUBLE_EQ(v.features_camera.distortion[0], 0.01);
  EXPECT_TRUE(contains(v.image_path, "undistorted.png"));
  bool warned = false;
  for (const std::string& w : s->warnings)
    warned |=
        contains(w, "view_0003.mve/meta.ini: line 9: [camera] translation: 'x' is not a finite number (view skipped)");
  EXPECT_TRUE(warned) << (s->warnings.empty() ? "" : s->warnings[0]);
}

TEST(MveScene, MissingPhotoSkipsTheViewUnlessPhotosAreOptional) {
  test::TempDir dir;
  test::write_mve_view(dir.path(), 0, mve_meta(0, "IMG_0", 0.8, kR, kT));
  test::write_mve_view(dir.path(), 1, mve_meta(1, "IMG_1", 0.8, kR, kT), 0, 0, false);
  Expected<Scene> s = load_mve_scene(dir.path().string(), {});
  ASSERT_TRUE(s);
  EXPECT_EQ(s->views.size(), 1u);
  SceneLoadOptions loose;
  loose.require_images = false;
  loose.fallback_width = 320;
  loose.fallback_height = 240;
  s = load_mve_scene(dir.path().string(), loose);
  ASSERT_TRUE(s);
  ASSERT_EQ(s->views.size(), 2u);
  EXPECT_TRUE(s->views[1].image_path.empty());
  EXPECT_DOUBLE_EQ(s->views[1].camera.fx, 0.8 * 320);
}

TEST(MveScene, PhotosWhoseAspectsDisagreeMakeABadView) {
  test::TempDir dir;
  test::write_mve_view(dir.path(), 0, mve_meta(0, "IMG_0", 0.8, kR, kT), 640, 480);
  test::write_mve_view(dir.path(), 1, mve_meta(1, "IMG_1", 0.8, kR, kT), 640, 480);
  test::write_text_file((dir.path() / "views/view_0000.mve/original.jpg").string(), test::png_header(1280, 960));
  test::write_text_file((dir.path() / "views/view_0001.mve/original.jpg").string(), test::png_header(960, 1280));
  Expected<Scene> s = load_mve_scene(dir.path().string(), {});
  ASSERT_TRUE(s) << s.error().message();
  ASSERT_EQ(s->views.size(), 1u);  // a scaled original is fine, a turned one is not
  EXPECT_EQ(s->views[0].id, 0u);
  ASSERT_FALSE(s->warnings.empty());
  EXPECT_TRUE(contains(s->warnings[0], "the photo is 640x480 but original is 960x1280: their aspects disagree"))
      << s->warnings[0];
}

TEST(MveScene, UsesTheDistortedOriginalWhenThereIsNoUndistortedPhoto) {
  test::TempDir dir;
  test::write_mve_view(dir.path(), 0, mve_meta(0, "IMG_0", 0.8, kR, kT, 0.05, -0.08), 0, 0, false);
  test::write_text_file((dir.path() / "views/view_0000.mve/original.JPG").string(), test::png_header(800, 600));
  Expected<Scene> s = load_mve_scene(dir.path().string(), {});
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_EQ(s->views[0].camera.model, CameraModel::kRadial);
  EXPECT_EQ(s->views[0].camera.distortion, (std::array<double, 4>{0.05, -0.08, 0, 0}));
  EXPECT_EQ(s->views[0].camera.width, 800u);
}

TEST(MveScene, NoUsableViewIsAnError) {
  test::TempDir dir;
  test::write_mve_view(dir.path(), 0, "[camera]\nfocal_length = 0\n[view]\nid = 0\nname = a\n");
  Expected<Scene> s = load_mve_scene(dir.path().string(), {});
  ASSERT_FALSE(s);
  EXPECT_TRUE(contains(s.error().message(), "no usable view")) << s.error().message();
  EXPECT_FALSE(load_mve_scene((dir.path() / "nothing").string(), {}));
}

TEST(MveScene, FindsTheMeshByMveRule) {
  test::TempDir dir;
  const fs::path root = dir.path();
  test::write_text_file((root / "a.ply").string(), "ply\n");
  EXPECT_EQ(find_mesh_in_folder(root.string(), nullptr), (root / "a.ply").string());
  test::write_text_file((root / "b.ply").string(), "ply\n");
  std::string why;
  EXPECT_EQ(find_mesh_in_folder(root.string(), &why), "");
  EXPECT_TRUE(contains(why, "2 PLY files")) << why;
  test::write_text_file((root / "surface-L2.ply").string(), "ply\n");
  EXPECT_EQ(find_mesh_in_folder(root.string(), nullptr), (root / "surface-L2.ply").string());
  test::write_text_file((root / "surface-L2-clean.ply").string(), "ply\n");
  test::write_text_file((root / "surface-L3-clean.ply").string(), "ply\n");
  const auto now = fs::file_time_type::clock::now();
  fs::last_write_time(root / "surface-L3-clean.ply", now - std::chrono::hours(1));
  fs::last_write_time(root / "surface-L2-clean.ply", now);
  EXPECT_EQ(find_mesh_in_folder(root.string(), nullptr), (root / "surface-L2-clean.ply").string());
}

TEST(MveScene, ObservationsComeFromPrebundleInPixels) {
  test::TempDir dir;
  const fs::path root = dir.path();
  test::write_mve_view(root, 0, mve_meta(0, "IMG_0", 0.8, Eigen::Matrix3d::Identity(), {0, 0, 2}), 640, 480);
  test::write_text_file((root / "synth_0.out").string(),
                        "drews 1.0\n1 1\n0.8 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 2\n0.5 -0.25 1\n1 2 3\n1 0 1 0\n");
  test::write_text_file((root / "prebundle.sfm").string(), prebundle_bytes({{0.f, 0.f, 0.125f, -0.0625f}}));
  Expected<Scene> s = load_scene(root.string());
  ASSERT_TRUE(s) << s.error().message();
  ASSERT_EQ(s->points.size(), 1u);
  ASSERT_EQ(s->points[0].observation_count, 1u);
  const Observation& o = s->observations[0];
  EXPECT_EQ(o.view, 0u);
  EXPECT_DOUBLE_EQ(o.x, 0.125 * 640 + 320);
  EXPECT_DOUBLE_EQ(o.y, -0.0625 * 640 + 240);
}

TEST(MveScene, BundleAndPrebundleThatDoNotBelongTogetherGiveAWarning) {
  test::TempDir dir;
  const fs::path root = dir.path();
  test::write_mve_view(root, 0, mve_meta(0, "IMG_0", 0.8, Eigen::Matrix3d::Identity(), {0, 0, 2}), 640, 480);
  // Feature 5 of view 0, but the prebundle has 2 features; and the bundle's camera is turned.
  test::write_text_file((root / "synth_0.out").string(),
                        "drews 1.0\n1 1\n0.8 0 0\n0 1 0\n-1 0 0\n0 0 1\n0 0 2\n0.5 -0.25 1\n1 2 3\n1 0 5 0\n");
  test::write_text_file((root / "prebundle.sfm").string(), prebundle_bytes({{0.f, 0.f, 0.125f, -0.0625f}}));
  Expected<Scene> s = load_scene(root.string());
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_EQ(s->points.size(), 1u);
  EXPECT_TRUE(s->observations.empty());
  std::string all;
  for (const std::string& w : s->warnings) all += w + "\n";
  EXPECT_TRUE(contains(all, "synth_0.out: camera 0 has another rotation than its meta.ini")) << all;
  EXPECT_TRUE(contains(all, "point 0 refers to feature 5 of view 0, which prebundle.sfm does not have")) << all;
}

}  // namespace
}  // namespace tangible

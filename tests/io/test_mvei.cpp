// MVE's MVEI images as depth maps: the header checks, the finest depth-L*.mvei of a view
// folder, quarter turns, and the shared scene's dmrecon maps.
#include "tangible/io/mvei.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/test_support.h"

namespace tangible {
namespace {

std::string le32(std::int32_t v) {
  std::string s(4, '\0');
  for (int i = 0; i < 4; ++i) s[i] = static_cast<char>((static_cast<std::uint32_t>(v) >> (8 * i)) & 0xFF);
  return s;
}

std::string mvei(std::int32_t w, std::int32_t h, std::int32_t channels, std::int32_t type, std::size_t value_bytes) {
  std::string b("\x89MVE_IMAGE\n", 11);
  b += le32(w) + le32(h) + le32(channels) + le32(type);
  return b + std::string(value_bytes, '\0');
}

std::string float_mvei(std::int32_t w, std::int32_t h, const std::vector<float>& values) {
  std::string b = mvei(w, h, 1, 9, 0);
  for (const float v : values) {
    std::uint32_t u = 0;
    std::memcpy(&u, &v, 4);
    b += le32(static_cast<std::int32_t>(u));
  }
  return b;
}

Expected<DepthImage> parse(const std::string& bytes) {
  return parse_mvei_depth(std::span(reinterpret_cast<const std::byte*>(bytes.data()), bytes.size()), "d.mvei");
}

TEST(Mvei, ReadsAFloatDepthMap) {
  const std::vector<float> values = {0, 1.5f, 2, 3, 4, 5};
  test::TempDir dir;
  test::write_text_file(dir.file("depth-L0.mvei"), float_mvei(3, 2, values));
  const Expected<DepthImage> d = read_mvei_depth(dir.file("depth-L0.mvei"));
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->width, 3u);
  EXPECT_EQ(d->height, 2u);
  EXPECT_TRUE(d->ray_distance);
  EXPECT_EQ(d->values, values);
  EXPECT_EQ(d->at(1, 0), 1.5f);
  EXPECT_EQ(d->at(2, 1), 5.0f);
}

TEST(Mvei, RefusesATruncatedFile) {
  const std::string whole = float_mvei(3, 2, {1, 2, 3, 4, 5, 6});
  const Expected<DepthImage> short_pixels = parse(whole.substr(0, whole.size() - 3));
  ASSERT_FALSE(short_pixels);
  EXPECT_EQ(short_pixels.error().path, "d.mvei");
  EXPECT_EQ(short_pixels.error().location, "byte " + std::to_string(whole.size() - 3));
  EXPECT_NE(short_pixels.error().reason.find("takes 51 bytes"), std::string::npos) << short_pixels.error().message();
  const Expected<DepthImage> short_header = parse(whole.substr(0, 20));
  ASSERT_FALSE(short_header);
  EXPECT_NE(short_header.error().message().find("header"), std::string::npos) << short_header.error().message();
  // Extra bytes are refused too: the header and the length must agree.
  EXPECT_FALSE(parse(whole + "x"));
}

TEST(Mvei, RefusesABadSignature) {
  std::string bytes = float_mvei(1, 1, {1});
  bytes[1] = 'X';
  const Expected<DepthImage> d = parse(bytes);
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().message(), "d.mvei: byte 0: not an MVE image (expected the signature \\x89MVE_IMAGE\\n)");
  EXPECT_FALSE(parse(""));
  EXPECT_FALSE(parse(std::string("\x89MVE_BLOB\n", 10)));
}

TEST(Mvei, RefusesAHostileHeaderBeforeAllocating) {
  // Huge, negative and zero sizes, with no pixels behind them: refused by the header alone.
  for (const auto& [w, h] : std::vector<std::pair<std::int32_t, std::int32_t>>{
           {0x7FFFFFFF, 0x7FFFFFFF}, {-504, 378}, {504, -1}, {0, 10}, {1 << 15, 1 << 14}}) {
    const Expected<DepthImage> d = parse(mvei(w, h, 1, 9, 16));
    ASSERT_FALSE(d) << w << "x" << h;
    EXPECT_EQ(d.error().location, "byte 11") << d.error().message();
  }
  // A plausible size that the file does not hold.
  const Expected<DepthImage> d = parse(mvei(16384, 16384, 1, 9, 16));
  ASSERT_FALSE(d);
  EXPECT_NE(d.error().reason.find("the file has 43"), std::string::npos) << d.error().message();
}

TEST(Mvei, RefusesOtherTypesAndChannels) {
  const Expected<DepthImage> bytes = parse(mvei(2, 2, 1, 1, 4));  // uint8
  ASSERT_FALSE(bytes);
  EXPECT_EQ(bytes.error().message(), "d.mvei: byte 23: pixel type uint8 (1) is not a depth map's (float)");
  const Expected<DepthImage> doubles = parse(mvei(2, 2, 1, 10, 32));
  ASSERT_FALSE(doubles);
  EXPECT_NE(doubles.error().reason.find("double"), std::string::npos);
  EXPECT_FALSE(parse(mvei(2, 2, 1, 99, 16)));
  const Expected<DepthImage> rgb = parse(mvei(2, 2, 3, 9, 48));
  ASSERT_FALSE(rgb);
  EXPECT_EQ(rgb.error().location, "byte 19");
}

TEST(Mvei, FindsTheFinestDepthMapOfAView) {
  test::TempDir dir;
  EXPECT_EQ(depth_map_path(dir.path().string()), "");
  for (const char* name : {"depth-L3.mvei", "depth-L1.mvei", "depth-L10.mvei", "depth-Lx.mvei", "depth-L.mvei",
                           "undist-L0.mvei", "depth-L0.png"})
    test::write_text_file(dir.file(name), "");
  EXPECT_EQ(std::filesystem::path(depth_map_path(dir.path().string())).filename(), "depth-L1.mvei");
  EXPECT_EQ(depth_map_path(dir.file("missing")), "");
}

TEST(Mvei, TurnsClockwiseByQuarterTurns) {
  // 3 x 2:  0 1 2
  //         3 4 5
  DepthImage d{3, 2, {0, 1, 2, 3, 4, 5}, true};
  const DepthImage one = rotate_depth_clockwise(d, 1);
  ASSERT_EQ(one.width, 2u);
  ASSERT_EQ(one.height, 3u);
  EXPECT_EQ(one.values, (std::vector<float>{3, 0, 4, 1, 5, 2}));
  // Pixel (x, y) goes to (H - 1 - y, x).
  EXPECT_EQ(one.at(2 - 1 - 0, 2), d.at(2, 0));
  EXPECT_EQ(rotate_depth_clockwise(d, 2).values, (std::vector<float>{5, 4, 3, 2, 1, 0}));
  EXPECT_EQ(rotate_depth_clockwise(d, 3).values, rotate_depth_clockwise(one, 2).values);
  EXPECT_EQ(rotate_depth_clockwise(d, 4).values, d.values);
  EXPECT_EQ(rotate_depth_clockwise(d, -1).values, rotate_depth_clockwise(d, 3).values);
}

TEST(SharedMvei, DmreconDepthMapsLoadAt504x378) {
  TANGIBLE_REQUIRE_SHARED("monstree/views/view_0000.mve/depth-L2.mvei");
  const std::filesystem::path views = test::shared_data() / "monstree" / "views";
  int count = 0;
  for (int v = 0; v < 23; ++v) {
    char folder[32];
    std::snprintf(folder, sizeof folder, "view_%04d.mve", v);
    const std::string path = depth_map_path((views / folder).string());
    ASSERT_EQ(std::filesystem::path(path).filename(), "depth-L2.mvei") << folder;
    const Expected<DepthImage> d = read_mvei_depth(path);
    ASSERT_TRUE(d) << d.error().message();
    EXPECT_EQ(d->width, 504u);
    EXPECT_EQ(d->height, 378u);
    std::size_t valid = 0, bad = 0;
    std::vector<float> depths;
    for (const float z : d->values) {
      if (z == 0) continue;
      if (!std::isfinite(z) || z < 0) ++bad;
      ++valid;
      depths.push_back(z);
    }
    EXPECT_EQ(bad, 0u) << folder;
    // The trunk fills much of each photo; its distances lie within the scene's size (camera
    // centres and the mesh span about 20 units).
    EXPECT_GT(valid, d->values.size() / 5) << folder;
    std::nth_element(depths.begin(), depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2), depths.end());
    const float median = depths[depths.size() / 2];
    EXPECT_GT(median, 1.0f) << folder;
    EXPECT_LT(median, 30.0f) << folder;
    ++count;
  }
  EXPECT_EQ(count, 23);
}

}  // namespace
}  // namespace tangible

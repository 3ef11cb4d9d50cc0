#include "tangible/scene/view_relief.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "tangible/io/mvei.h"

namespace tangible {

namespace {

// The part of the box's depth that the pressed far scene gets at least, and how far in front of
// the box's back face it ends (so the device reaches all of it).
constexpr double kMinPressedBoxFraction = 0.05;
constexpr double kBackMarginBoxFraction = 0.1;

}  // namespace

const char* to_string(ReliefMode mode) {
  switch (mode) {
    case ReliefMode::kOff: return "off";
    case ReliefMode::kDepth: return "depth";
    case ReliefMode::kFill: return "fill";
  }
  return "off";
}

std::optional<ReliefMode> parse_relief_mode(std::string_view text) {
  if (text == "off") return ReliefMode::kOff;
  if (text == "depth") return ReliefMode::kDepth;
  if (text == "fill") return ReliefMode::kFill;
  return std::nullopt;
}

ReliefReach relief_reach(const Relief& relief, const WorkspaceMap& map) {
  double mesh_far = 0;
  for (std::size_t i = 0; i < relief.source.size(); ++i)
    if (relief.source[i] == ReliefSource::kMesh) mesh_far = std::max<double>(mesh_far, relief.depth[i]);
  const double center = map.box_center_camera().z();
  const double half_depth = map.box_half_extent_camera().z();
  ReliefReach reach;
  reach.keep_depth = std::max(center, mesh_far);
  reach.max_depth = std::max(center + (1 - 2 * kBackMarginBoxFraction) * half_depth,
                             reach.keep_depth + kMinPressedBoxFraction * 2 * half_depth);
  return reach;
}

void press_into_reach(Relief& relief, const ReliefReach& reach) {
  const double keep = reach.keep_depth, far = reach.max_depth;
  if (!(keep > 0) || !(far > keep)) return;
  const double inv_far = 1 / far, slope = (1 / keep - inv_far) * keep;
  for (std::size_t i = 0; i < relief.depth.size(); ++i) {
    const ReliefSource s = relief.source[i];
    if (s == ReliefSource::kNone || s == ReliefSource::kMesh || !(relief.depth[i] > keep)) continue;
    relief.depth[i] = static_cast<float>(1 / (inv_far + slope / relief.depth[i]));
  }
  if (relief.backdrop_depth > keep) relief.backdrop_depth = 1 / (inv_far + slope / relief.backdrop_depth);
}

Expected<Relief> view_relief(const View& view, SceneFormat format, std::span<const float> positions,
                             std::span<const std::uint32_t> faces, std::span<const FaceId> view_faces,
                             ReliefMode mode) {
  if (mode == ReliefMode::kOff) return make_error("no relief is asked for (--relief off)");
  std::optional<DepthImage> depth;
  if (format == SceneFormat::kMve && !view.image_path.empty()) {
    const std::string path = depth_map_path(std::filesystem::path(view.image_path).parent_path().string());
    if (!path.empty()) {
      Expected<DepthImage> read = read_mvei_depth(path);
      if (!read) return read.error();
      depth = std::move(*read);
    }
  }
  ReliefOptions options;
  options.source = mode == ReliefMode::kFill ? ReliefOptions::Source::kFill : ReliefOptions::Source::kDepth;
  options.depth_map_turns = view.upright_turns;
  Expected<Relief> relief = build_relief(ViewCamera(view.camera.pinhole(), view.camera_R_world, view.camera_t_world),
                                         positions, faces, view_faces, depth ? &*depth : nullptr, options);
  if (!relief) return make_error("view " + view.name + ": its relief: " + relief.error().message());
  return relief;
}

Expected<Relief> build_view_relief(const View& view, SceneFormat format, const ViewSetup& setup,
                                   std::span<const float> positions, std::span<const std::uint32_t> faces,
                                   ReliefMode mode) {
  Expected<Relief> relief = view_relief(view, format, positions, faces, setup.faces, mode);
  if (relief) press_into_reach(*relief, relief_reach(*relief, setup.workspace));
  return relief;
}

Image relief_depth_image(const Relief& relief) {
  Image image = Image::filled(relief.width, relief.height, 3, 0);
  double nearest = std::numeric_limits<double>::infinity(), farthest = 0;
  for (std::size_t i = 0; i < relief.depth.size(); ++i)
    if (relief.source[i] != ReliefSource::kNone) {
      nearest = std::min<double>(nearest, relief.depth[i]);
      farthest = std::max<double>(farthest, relief.depth[i]);
    }
  if (!(farthest > 0)) return image;
  const double inv_near = 1 / nearest, inv_far = 1 / farthest;
  const double span = inv_near > inv_far ? inv_near - inv_far : 1;
  for (std::size_t i = 0; i < relief.depth.size(); ++i) {
    if (relief.source[i] == ReliefSource::kNone) continue;
    const double u = (1 / static_cast<double>(relief.depth[i]) - inv_far) / span;
    const auto grey = static_cast<std::uint8_t>(std::lround(32 + 223 * std::clamp(u, 0.0, 1.0)));
    std::fill_n(image.pixels.begin() + static_cast<std::ptrdiff_t>(3 * i), 3, grey);
  }
  return image;
}

}  // namespace tangible

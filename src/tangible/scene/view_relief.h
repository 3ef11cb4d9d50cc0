// The relief a view is touched with (issue 23): the relief of scene/relief.h for one view of
// a scene, with that view's depth map where the scene has one, fitted into the device's reach.
// The verbs' --relief picks the mode; SceneSession adds the result to a view's own model.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "tangible/core/expected.h"
#include "tangible/io/image.h"
#include "tangible/io/scene_data.h"
#include "tangible/scene/relief.h"
#include "tangible/scene/view_setup.h"
#include "tangible/scene/workspace.h"

namespace tangible {

// kOff: the view's faces alone; kDepth: the mesh's depth and the view's depth map (pixels with
// neither stay intangible); kFill: every pixel (ReliefOptions::Source::kFill).
enum class ReliefMode : std::uint8_t { kOff, kDepth, kFill };
const char* to_string(ReliefMode mode);                              // "off", "depth", "fill"
std::optional<ReliefMode> parse_relief_mode(std::string_view text);  // the same names

// Where the device reaches along the camera's z: depths up to `keep_depth` stay as they are;
// farther ones are pressed into (keep_depth, max_depth]. From the view's fitted map: keep_depth
// is the farther of the box's centre and the mesh's farthest relief depth (the mesh's depth
// plus the relief's offset, over the pixels the mesh covers); max_depth is a tenth of the box's
// depth in front of its back face (so the device reaches it), or a twentieth of the box's depth
// beyond keep_depth where that is farther (a mesh that reaches the back of the box).
struct ReliefReach {
  double keep_depth = 0, max_depth = 0;
};
ReliefReach relief_reach(const Relief& relief, const WorkspaceMap& map);

// Moves every pixel not on the mesh whose depth is beyond reach.keep_depth along its own ray
// (its pixel does not change) to the depth whose inverse is linear in the old one's: 1/z' =
// 1/max + (1/keep - 1/max) * keep/z, so keep_depth stays, infinity goes to max_depth, and the
// order of depths is kept. The relief's box stays within max_depth, and its walls within the
// device box, while what lies within reach keeps its depth.
void press_into_reach(Relief& relief, const ReliefReach& reach);

// The relief of a registered view at its true depths: its photo's camera, the mesh's
// `view_faces` (positions, faces), and the depth map beside the view for an MVE scene (io/mvei.h:
// depth_map_path). An error for kOff, a depth map that cannot be read (naming it), or no depth
// at all.
Expected<Relief> view_relief(const View& view, SceneFormat format, std::span<const float> positions,
                             std::span<const std::uint32_t> faces, std::span<const FaceId> view_faces, ReliefMode mode);

// The relief a view is touched with: view_relief of `setup`'s faces, then
// press_into_reach(relief_reach(relief, setup.workspace)).
Expected<Relief> build_view_relief(const View& view, SceneFormat format, const ViewSetup& setup,
                                   std::span<const float> positions, std::span<const std::uint32_t> faces,
                                   ReliefMode mode);

// The relief's depth as a grey RGB image of its grid: 255 at its nearest point down to 32 at its
// farthest, linear in inverse depth (so near detail keeps its contrast); 0 where it has none.
Image relief_depth_image(const Relief& relief);

}  // namespace tangible

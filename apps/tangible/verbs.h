// The verbs that tests call as functions: what CLI11 parses into (`<Verb>Args`), the work
// (`run_<verb>`, which prints nothing) and what it found (`<Verb>Summary`). The other verbs keep
// theirs inside their own .cpp; each verb's file also holds its printer and its CLI11 wiring.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tangible/core/expected.h"
#include "tangible/core/types.h"

namespace tangible::cli {

// `tangible info FILE`.
struct InfoArgs {
  std::string input;                                        // a scene folder, a mesh or a .tgc cache
  std::string images;                                       // --images: a COLMAP model's photo folder
  bool no_upright = false, tangible = false, json = false;  // --tangible: per-view tangible fractions
};

// What `info` prints: for a scene, scene_info_json's keys; for a mesh or a cache, file, kind
// ("mesh" or "cache"), vertices, faces, bbox_min, bbox_max, and for a cache edges and prep.
struct InfoSummary {
  bool scene = false;
  nlohmann::json info;
};

Expected<InfoSummary> run_info(const InfoArgs& args);

// `tangible render SCENE --out FRAME.png ...`.
struct RenderArgs {
  std::string scene, view, proxy, trace, size, out, haptics_model, images;
  double zoom = 1;
  std::optional<std::int64_t> sequence;  // --sequence N: given, N frames
  std::string workspace;                 // --workspace WxHxD (mm); empty: the Touch's
  double cursor_radius_mm = 2.5;         // --cursor-radius (kCursorRadiusMm)
  std::optional<std::string> relief;     // --relief off|depth|fill (default off; fill with --relief-depth)
  std::string relief_depth;              // --relief-depth OUT.png
  bool tint = false, no_upright = false, json = false;
};

// The cursor of a single frame, where --proxy or --trace placed one.
struct RenderedCursor {
  Vec3f world = Vec3f::Zero();
  float radius_world = 0;
  bool contact = false;
  std::optional<Eigen::Vector2d> frame_pixel;  // none behind the camera
  // "visible", "occluded" (the mesh is in front of the whole ball), "off-screen" (outside the
  // frame) or "behind-camera" (not drawn).
  std::string state;
};

// One frame of a --sequence: its file, the time it shows the trace up to, and that many rows.
struct SequenceFrame {
  std::string file;
  double t_ms = 0;
  std::size_t rows = 0;
  bool contact = false;  // at the last row shown
};

struct RenderSummary {
  std::string out;  // --out as given
  std::uint32_t width = 0, height = 0;
  std::uint32_t view_index = 0, view_id = 0;
  std::string view_name;
  std::size_t view_faces = 0;  // faces of the mesh in the view
  std::string relief = "off";  // the relief drawn behind the mesh
  std::size_t relief_faces = 0;
  double mesh_fraction = 0, relief_fraction = 0;  // of the photo: tangible by the mesh, and with the relief
  std::string relief_depth;                       // --relief-depth as given
  double depth_pass_ms = 0;
  std::string renderer;  // the OpenGL renderer and version
  // A single frame (no --sequence):
  double frame_ms = 0;  // compose and read back
  std::size_t trace_markers = 0;
  std::optional<RenderedCursor> cursor;
  // A sequence (--sequence): one entry per frame written, else empty.
  std::vector<SequenceFrame> frames;
  std::size_t trace_rows = 0;
  std::uint64_t depth_passes = 0;
  double frames_ms = 0;  // all frames, composed and written

  bool is_sequence() const { return !frames.empty(); }
};

Expected<RenderSummary> run_render(const RenderArgs& args);

}  // namespace tangible::cli

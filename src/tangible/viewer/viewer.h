// The tangible photo viewer (paper Sec. 3.1, 4, 5.2): a GLFW window with the photo, the
// occluded haptic cursor and a Dear ImGui panel; arrow keys walk through the photos, the
// servo loop runs beside it at 1 kHz and the workspace mapping follows the view and the zoom.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "tangible/core/expected.h"
#include "tangible/devices/device.h"
#include "tangible/haptics/force_model.h"
#include "tangible/haptics/servo_loop.h"
#include "tangible/scene/scene_session.h"

namespace tangible {

struct ViewerOptions {
  std::uint32_t window_width = 1280, window_height = 960;
  bool visible = true;  // false: a hidden window (tests under Xvfb)
  bool vsync = true;
  std::uint32_t first_view = kInvalidId;  // kInvalidId: the walkthrough's first
  ForceParams force;                      // the god-object preset
  double cursor_radius_mm = 2.5;          // the cursor ball, in device mm (kCursorRadiusMm)
  std::string box_source = "default";     // where the device box came from ("flag", "device", "default"), for the panel
  bool realtime = true;                   // ask for SCHED_FIFO for the servo thread
  std::string output_dir = ".";           // screenshots (P, F12) and traces (R) go here
  bool panel = true;
};

// What the viewer shows now (for the panel, tests and the CLI's summary).
struct ViewerStatus {
  std::uint32_t view = kInvalidId;  // index into Scene::views
  double zoom = 1;
  bool tint = false;
  bool cursor_shown = true;
  bool recording = false;
  std::uint64_t frames = 0;
  double frame_ms = 0;        // the last frame's CPU time, compose to swap
  double view_switch_ms = 0;  // the last view change: select, decode, upload, depth pass
  double depth_pass_ms = 0;
  // The parts of the last view change: the view's setup (clipping, first visit only), decoding
  // the photo, uploading it and the view's faces, and building the servo loop's world.
  double setup_ms = 0, decode_ms = 0, upload_ms = 0, world_ms = 0;
  std::uint64_t view_switches = 0;
  std::string last_screenshot, last_trace;
};

// Threads: the thread that calls open() owns the window and the GL context and must make
// every other call; the servo thread runs inside. Keys: left/right previous/next photo, up/down
// the row above/below, +/- (or Ctrl+wheel) zoom about the cursor, 0 zoom 1, T tint, R record a
// trace, P or F12 screenshot, H hide/show the cursor, Esc/Q quit; with the mouse device the pointer moves the cursor
// across the photo and the wheel (or PageUp/PageDown) moves it in depth.
class Viewer {
 public:
  static Expected<std::unique_ptr<Viewer>> open(SceneSession session, std::unique_ptr<Device> device,
                                                const ViewerOptions& options);
  ~Viewer();
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;

  // One frame: events, the servo state, the composition, the panel, swap. An error stops it.
  Status frame();
  bool should_close() const;
  void request_close();

  // Input as the window's callbacks deliver it (tests call them too; GLFW key codes).
  void on_key(int key, int action, int mods);
  void on_scroll(double dy, bool ctrl);
  void on_pointer(double window_x, double window_y);

  Status show_view(std::uint32_t view_index);
  Status set_zoom(double zoom);
  // Writes the composition (the photo, cursor and overlays, not the panel) as PNG.
  Status save_screenshot(const std::string& path);

  const ViewerStatus& status() const;
  const ViewState& view_state() const;
  // The servo loop's latest state (world proxy, contact, ...) and its timing over the last second.
  ServoSnapshot servo_state() const;
  LiveTiming live_timing() const;
  // The frame pixel (top-left origin) where a world point is drawn in the current frame, and
  // the camera depth of the view's mesh there (none where the mesh is not).
  std::optional<Eigen::Vector2d> frame_pixel_of(const Vec3d& world) const;
  std::optional<double> mesh_depth_at(const Eigen::Vector2d& frame_pixel) const;
  // H: hide or show the cursor (to see the photo alone).
  void set_cursor_shown(bool shown);
  const SceneSession& session() const;
  Device& device();
  // The frame (framebuffer) size in pixels.
  std::pair<std::uint32_t, std::uint32_t> frame_size() const;

 private:
  struct Impl;
  explicit Viewer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace tangible

// The composition the user sees (paper Sec. 3.1): the photo, letterboxed; the view's clipped
// mesh in the depth buffer only; the haptic cursor drawn with GL_LEQUAL so surfaces hide it;
// the force line (Fig. 9d), the tangible-region tint and the trace overlay (Fig. 13).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include <Eigen/Core>

#include "tangible/core/expected.h"
#include "tangible/core/types.h"
#include "tangible/io/image.h"
#include "tangible/render/render_target.h"
#include "tangible/scene/camera.h"
#include "tangible/scene/registration.h"

namespace tangible {

// Where the photo lies in the frame: pixels, top-left origin, and the zoom about an ideal
// pixel of the photo (that pixel stays where it was on screen; the workspace map zooms the same way).
struct PhotoLayout {
  double x = 0, y = 0, width = 0, height = 0;  // the letterboxed photo rectangle in the frame
  double zoom = 1;
  Eigen::Vector2d zoom_center_pixel = Eigen::Vector2d::Zero();  // ideal photo pixel

  // The frame pixel (continuous, top-left origin) of an ideal photo pixel, and back.
  Eigen::Vector2d frame_from_photo(const Eigen::Vector2d& photo_pixel, double photo_width, double photo_height) const;
  Eigen::Vector2d photo_from_frame(const Eigen::Vector2d& frame_pixel, double photo_width, double photo_height) const;
};

// The largest rectangle of the photo's aspect centred in a frame.
PhotoLayout letterbox(std::uint32_t frame_width, std::uint32_t frame_height, std::uint32_t photo_width,
                      std::uint32_t photo_height);

struct CursorDraw {
  bool visible = true;
  Vec3f proxy_world = Vec3f::Zero();
  Vec3f force_world_N = Vec3f::Zero();  // drawn as a line from the proxy when contact is true
  bool contact = false;
  float radius_world = 0.01f;
  float line_world_per_N = 0.01f;  // force line length per newton
};

struct TraceMarker {
  Vec3f position_world = Vec3f::Zero();
  Vec3f force_world_N = Vec3f::Zero();
};

struct FrameStyle {
  bool tint_tangible = false;  // tint where the mesh (tint_rgb) or the relief (relief_tint_rgb) has depth (T)
  Eigen::Vector3f tint_rgb{0.15f, 0.75f, 0.95f};
  Eigen::Vector3f relief_tint_rgb{0.98f, 0.60f, 0.12f};
  float tint_amount = 0.35f;
  Eigen::Vector3f cursor_free_rgb{0.90f, 0.08f, 0.08f};     // red, as in the paper
  Eigen::Vector3f cursor_contact_rgb{1.00f, 0.78f, 0.10f};  // the contact cue: amber
  Eigen::Vector3f force_rgb{0.95f, 0.05f, 0.05f};
  Eigen::Vector3f trace_rgb{0.10f, 0.45f, 0.95f};
  Eigen::Vector3f border_rgb{0.06f, 0.06f, 0.06f};  // outside the letterbox
};

// Threads: the thread whose GL context is current (the graphics thread). The depth pass runs
// only when the view, the zoom or the frame size changed, so a frame's cost does not depend
// on the mesh's size.
class PhotoView {
 public:
  static Expected<PhotoView> create();
  PhotoView(PhotoView&&) noexcept;
  PhotoView& operator=(PhotoView&&) noexcept;
  ~PhotoView();

  // The whole mesh (positions: 3 floats per vertex; faces: 3 ids each), uploaded once; views
  // select their faces from it.
  Status set_mesh(std::span<const float> positions, std::span<const std::uint32_t> faces);
  // A view: its undistorted photo's camera (the photo may be distorted: the shader samples it
  // through the lens model, so what is shown is the pinhole image), near/far, the faces that
  // hide the cursor (sorted ids into set_mesh's faces), and the photo (RGBA or RGB).
  Status set_view(const Image& photo, const ViewCamera& camera, const DepthRange& depth, std::span<const FaceId> faces);
  // The view's relief (world positions: 3 floats per vertex; faces: 3 ids each), drawn in the
  // depth pass after the view's faces, so it hides the cursor too where the mesh does not; far
  // grows to hold it. set_view() drops it; empty spans draw none.
  Status set_relief(std::span<const float> positions, std::span<const std::uint32_t> faces);
  // Zoom (>= 1 keeps the photo inside the frame) about an ideal photo pixel; absolute.
  void set_zoom(double zoom, const Eigen::Vector2d& center_pixel);

  // Draws one frame of this size into the view's own target (see target()).
  Status compose(std::uint32_t width, std::uint32_t height, const CursorDraw& cursor,
                 std::span<const TraceMarker> trace, const FrameStyle& style = {});

  const RenderTarget& target() const;
  const PhotoLayout& layout() const;
  // The frame pixel (top-left origin) where a world point is drawn; nullopt behind the camera.
  std::optional<Eigen::Vector2d> frame_pixel_of(const Vec3d& world) const;
  // The camera depth of the mesh or the relief at a frame pixel (the depth pass), nullopt where
  // there is none.
  std::optional<double> mesh_depth_at(const Eigen::Vector2d& frame_pixel) const;
  // Milliseconds of the last depth pass (view switch, zoom or resize), and how many there were.
  double last_depth_pass_ms() const;
  std::uint64_t depth_passes() const;

 private:
  struct Impl;
  explicit PhotoView(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace tangible

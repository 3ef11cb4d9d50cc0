// Photos of a mesh rendered by tangible itself (for `tangible make-sample`): Lambert shading
// under a camera-side light, a procedural surface texture and per-vertex colour, offscreen.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>

#include "tangible/core/expected.h"
#include "tangible/io/image.h"
#include "tangible/scene/camera.h"
#include "tangible/scene/registration.h"

namespace tangible {

struct MeshPhotoStyle {
  std::array<float, 3> sky_top{0.55f, 0.66f, 0.80f};  // background gradient, linear RGB
  std::array<float, 3> sky_bottom{0.86f, 0.86f, 0.82f};
  float texture_period = 0.05f;  // world units per period of the procedural texture (stone grain)
  float ambient = 0.25f;
};

// Threads: one thread, the one whose GL context (OffscreenContext) is current.
class MeshPhotoRenderer {
 public:
  // Needs a current OpenGL 3.3 core context.
  static Expected<MeshPhotoRenderer> create();
  MeshPhotoRenderer(MeshPhotoRenderer&&) noexcept;
  MeshPhotoRenderer& operator=(MeshPhotoRenderer&&) noexcept;
  ~MeshPhotoRenderer();

  // positions: 3 floats per vertex; faces: 3 vertex ids each; vertex_rgb: empty (grey) or
  // 3 bytes per vertex (albedo). Copied to the GPU; the spans may go away afterwards.
  Status set_mesh(std::span<const float> positions, std::span<const std::uint32_t> faces,
                  std::span<const std::uint8_t> vertex_rgb = {});

  // The photo the camera would take: camera.intrinsics().width x height pixels, RGB (3 channels),
  // rows top to bottom, the pinhole model (an undistorted photo). `depth`: near/far planes.
  Expected<Image> render(const ViewCamera& camera, const DepthRange& depth, const MeshPhotoStyle& style = {});

 private:
  struct Impl;
  explicit MeshPhotoRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace tangible

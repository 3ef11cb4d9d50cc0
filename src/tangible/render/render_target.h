// An offscreen frame: a framebuffer object with an RGBA8 colour and a 32-bit float depth
// attachment, and reading it back as an image (rows top to bottom).
#pragma once

#include <cstdint>

#include "tangible/core/expected.h"
#include "tangible/io/image.h"
#include "tangible/render/gl_objects.h"

namespace tangible {

class RenderTarget {
 public:
  RenderTarget() = default;
  // An error when the driver cannot make a complete framebuffer of this size.
  static Expected<RenderTarget> create(std::uint32_t width, std::uint32_t height);

  void bind() const;  // as the draw and read framebuffer, viewport = the whole target
  std::uint32_t width() const { return width_; }
  std::uint32_t height() const { return height_; }
  GLuint framebuffer() const { return framebuffer_.get(); }
  GLuint depth_texture() const { return depth_.get(); }

  // The colour as RGB (3 channels) or RGBA, top row first.
  Image read_color(std::uint32_t channels = 3) const;
  // One depth value (window coordinates: x right, y DOWN from the top row), in [0, 1].
  float read_depth(std::uint32_t x, std::uint32_t y_from_top) const;

 private:
  gl::Framebuffer framebuffer_;
  gl::Texture color_;
  gl::Texture depth_;
  std::uint32_t width_ = 0, height_ = 0;
};

}  // namespace tangible

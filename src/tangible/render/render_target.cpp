#include "tangible/render/render_target.h"

#include <cstring>
#include <vector>

namespace tangible {

Expected<RenderTarget> RenderTarget::create(std::uint32_t width, std::uint32_t height) {
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  if (width == 0 || height == 0 || width > static_cast<std::uint32_t>(max_size) ||
      height > static_cast<std::uint32_t>(max_size)) {
    return make_error("cannot render " + std::to_string(width) + " x " + std::to_string(height) +
                      " pixels: the driver's limit is " + std::to_string(max_size));
  }
  RenderTarget t;
  t.width_ = width;
  t.height_ = height;
  const auto w = static_cast<GLsizei>(width), h = static_cast<GLsizei>(height);
  t.color_ = gl::make_texture();
  glBindTexture(GL_TEXTURE_2D, t.color_.get());
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  t.depth_ = gl::make_texture();
  glBindTexture(GL_TEXTURE_2D, t.depth_.get());
  glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, w, h, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glBindTexture(GL_TEXTURE_2D, 0);
  t.framebuffer_ = gl::make_framebuffer();
  glBindFramebuffer(GL_FRAMEBUFFER, t.framebuffer_.get());
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t.color_.get(), 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, t.depth_.get(), 0);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (status != GL_FRAMEBUFFER_COMPLETE) return make_error("the driver cannot make an RGBA8 + depth32F framebuffer");
  if (std::string e = gl::pending_error(); !e.empty()) return make_error("creating the framebuffer: " + e);
  return t;
}

void RenderTarget::bind() const {
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_.get());
  glViewport(0, 0, static_cast<GLsizei>(width_), static_cast<GLsizei>(height_));
}

Image RenderTarget::read_color(std::uint32_t channels) const {
  Image image = Image::filled(width_, height_, channels);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_.get());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, static_cast<GLsizei>(width_), static_cast<GLsizei>(height_), channels == 4 ? GL_RGBA : GL_RGB,
               GL_UNSIGNED_BYTE, image.pixels.data());
  // GL's rows go bottom to top.
  const std::size_t row = std::size_t{width_} * channels;
  std::vector<std::uint8_t> swap(row);
  for (std::uint32_t y = 0; y < height_ / 2; ++y) {
    std::uint8_t* a = image.pixels.data() + y * row;
    std::uint8_t* b = image.pixels.data() + (height_ - 1 - y) * row;
    std::memcpy(swap.data(), a, row);
    std::memcpy(a, b, row);
    std::memcpy(b, swap.data(), row);
  }
  return image;
}

float RenderTarget::read_depth(std::uint32_t x, std::uint32_t y_from_top) const {
  float depth = 1.0f;
  glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_.get());
  glReadPixels(static_cast<GLint>(x), static_cast<GLint>(height_ - 1 - y_from_top), 1, 1, GL_DEPTH_COMPONENT, GL_FLOAT,
               &depth);
  return depth;
}

}  // namespace tangible

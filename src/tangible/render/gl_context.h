// OpenGL contexts: a headless OpenGL 3.3 core context through EGL (Mesa's surfaceless
// platform, so no display or X server is needed), for `tangible render`, make-sample and tests.
#pragma once

#include <memory>
#include <string>

#include "tangible/core/expected.h"

namespace tangible {

class OffscreenContext {
 public:
  // Creates the context and makes it current on the calling thread. An error says why (no
  // EGL, no Mesa driver, no 3.3 core profile).
  static Expected<OffscreenContext> create();
  OffscreenContext(OffscreenContext&&) noexcept;
  OffscreenContext& operator=(OffscreenContext&&) noexcept;
  ~OffscreenContext();

  void make_current() const;
  // GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile) Mesa 22.3.6".
  std::string description() const;

 private:
  struct Impl;
  explicit OffscreenContext(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace tangible

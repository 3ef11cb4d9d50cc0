// Small owning wrappers of OpenGL objects (buffers, vertex arrays, textures, framebuffers,
// programs) and shader compilation with the driver's log in the error. Needs a current context.
#pragma once

#include <epoxy/gl.h>

#include <string>
#include <utility>

#include "tangible/core/expected.h"

namespace tangible::gl {

// One GL name with its delete function; move-only.
template <void (*Delete)(GLuint)>
class Handle {
 public:
  Handle() = default;
  explicit Handle(GLuint id) : id_(id) {}
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, 0)) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, 0);
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }
  GLuint get() const { return id_; }
  void reset() {
    if (id_ != 0) Delete(id_);
    id_ = 0;
  }

 private:
  GLuint id_ = 0;
};

void delete_buffer(GLuint id);
void delete_vertex_array(GLuint id);
void delete_texture(GLuint id);
void delete_framebuffer(GLuint id);
void delete_renderbuffer(GLuint id);
void delete_program(GLuint id);

using Buffer = Handle<delete_buffer>;
using VertexArray = Handle<delete_vertex_array>;
using Texture = Handle<delete_texture>;
using Framebuffer = Handle<delete_framebuffer>;
using Renderbuffer = Handle<delete_renderbuffer>;
using Program = Handle<delete_program>;

Buffer make_buffer();
VertexArray make_vertex_array();
Texture make_texture();
Framebuffer make_framebuffer();
Renderbuffer make_renderbuffer();

// Compiles and links a vertex + fragment shader pair (GLSL 330 core). `name` labels errors.
Expected<Program> make_program(const std::string& name, const char* vertex_source, const char* fragment_source);
GLint uniform(const Program& program, const char* name);

// The first pending GL error as text ("GL_OUT_OF_MEMORY"), or empty when there is none.
std::string pending_error();

}  // namespace tangible::gl

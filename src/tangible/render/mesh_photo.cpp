#include "tangible/render/mesh_photo.h"

#include <vector>

#include "tangible/render/gl_objects.h"
#include "tangible/render/render_target.h"

namespace tangible {

namespace {

constexpr const char* kSkyVertex = R"(#version 330 core
out float height;
void main() {
  vec2 p = vec2((gl_VertexID == 1) ? 3.0 : -1.0, (gl_VertexID == 2) ? 3.0 : -1.0);
  height = p.y * 0.5 + 0.5;
  gl_Position = vec4(p, 1.0, 1.0);
})";
constexpr const char* kSkyFragment = R"(#version 330 core
in float height;
uniform vec3 top;
uniform vec3 bottom;
out vec4 color;
void main() { color = vec4(pow(mix(bottom, top, clamp(height, 0.0, 1.0)), vec3(1.0 / 2.2)), 1.0); })";

// Lambert under a light near the camera, per-vertex albedo, and a procedural grain (value
// noise of the world position, two octaves) so the photo has texture a viewer can read.
constexpr const char* kMeshVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 albedo;
uniform mat4 view_projection;
uniform mat3 camera_R_world;
out vec3 world;
out vec3 camera_normal;
out vec3 base;
void main() {
  world = position;
  camera_normal = camera_R_world * normal;
  base = albedo;
  gl_Position = view_projection * vec4(position, 1.0);
})";
constexpr const char* kMeshFragment = R"(#version 330 core
in vec3 world;
in vec3 camera_normal;
in vec3 base;
uniform float period;
uniform float ambient;
out vec4 color;
float hash(vec3 p) {
  p = fract(p * 0.3183099 + vec3(0.11, 0.17, 0.13));
  p *= 17.0;
  return fract(p.x * p.y * p.z * (p.x + p.y + p.z));
}
float noise(vec3 x) {
  vec3 i = floor(x);
  vec3 f = fract(x);
  f = f * f * (3.0 - 2.0 * f);
  return mix(mix(mix(hash(i + vec3(0, 0, 0)), hash(i + vec3(1, 0, 0)), f.x),
                 mix(hash(i + vec3(0, 1, 0)), hash(i + vec3(1, 1, 0)), f.x), f.y),
             mix(mix(hash(i + vec3(0, 0, 1)), hash(i + vec3(1, 0, 1)), f.x),
                 mix(hash(i + vec3(0, 1, 1)), hash(i + vec3(1, 1, 1)), f.x), f.y), f.z);
}
void main() {
  vec3 n = normalize(camera_normal);
  if (n.z > 0.0) n = -n;  // two-sided: reconstructed meshes have flipped faces
  vec3 to_light = normalize(vec3(-0.4, -0.6, -1.0));
  float diffuse = max(dot(n, to_light), 0.0);
  float grain = 0.65 * noise(world / period) + 0.35 * noise(world / (0.23 * period));
  vec3 linear = base * (0.78 + 0.44 * grain) * (ambient + (1.0 - ambient) * diffuse);
  color = vec4(pow(clamp(linear, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0);
})";

}  // namespace

struct MeshPhotoRenderer::Impl {
  gl::Program sky, mesh;
  gl::VertexArray empty_vao, mesh_vao;
  gl::Buffer positions, normals, albedo, indices;
  GLsizei index_count = 0;
};

MeshPhotoRenderer::MeshPhotoRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MeshPhotoRenderer::MeshPhotoRenderer(MeshPhotoRenderer&&) noexcept = default;
MeshPhotoRenderer& MeshPhotoRenderer::operator=(MeshPhotoRenderer&&) noexcept = default;
MeshPhotoRenderer::~MeshPhotoRenderer() = default;

Expected<MeshPhotoRenderer> MeshPhotoRenderer::create() {
  auto impl = std::make_unique<Impl>();
  Expected<gl::Program> sky = gl::make_program("sky", kSkyVertex, kSkyFragment);
  if (!sky) return sky.error();
  Expected<gl::Program> mesh = gl::make_program("mesh photo", kMeshVertex, kMeshFragment);
  if (!mesh) return mesh.error();
  impl->sky = std::move(*sky);
  impl->mesh = std::move(*mesh);
  impl->empty_vao = gl::make_vertex_array();
  return MeshPhotoRenderer(std::move(impl));
}

Status MeshPhotoRenderer::set_mesh(std::span<const float> positions, std::span<const std::uint32_t> faces,
                                   std::span<const std::uint8_t> vertex_rgb) {
  const std::size_t vertex_count = positions.size() / 3;
  if (!vertex_rgb.empty() && vertex_rgb.size() != vertex_count * 3) {
    return make_error("vertex colours: " + std::to_string(vertex_rgb.size() / 3) + " for " +
                      std::to_string(vertex_count) + " vertices");
  }
  for (std::uint32_t v : faces) {
    if (v >= vertex_count)
      return make_error("a face names vertex " + std::to_string(v) + " of " + std::to_string(vertex_count));
  }
  // Area-weighted vertex normals (the cross products' sum), for smooth shading.
  std::vector<float> normals(positions.size(), 0.0f);
  for (std::size_t f = 0; f + 2 < faces.size(); f += 3) {
    const Vec3f a = Eigen::Map<const Vec3f>(&positions[3 * std::size_t{faces[f]}]);
    const Vec3f b = Eigen::Map<const Vec3f>(&positions[3 * std::size_t{faces[f + 1]}]);
    const Vec3f c = Eigen::Map<const Vec3f>(&positions[3 * std::size_t{faces[f + 2]}]);
    const Vec3f n = (b - a).cross(c - a);
    for (std::size_t k = 0; k < 3; ++k) Eigen::Map<Vec3f>(&normals[3 * std::size_t{faces[f + k]}]) += n;
  }
  for (std::size_t v = 0; v < vertex_count; ++v) {
    Eigen::Map<Vec3f> n(&normals[3 * v]);
    const float length = n.norm();
    if (length > 0) n /= length;
  }
  std::vector<float> albedo(positions.size(), 0.7f);
  for (std::size_t i = 0; i < vertex_rgb.size(); ++i) {
    const float srgb = vertex_rgb[i] / 255.0f;
    albedo[i] = srgb * srgb;  // about linear
  }

  Impl& m = *impl_;
  m.mesh_vao = gl::make_vertex_array();
  glBindVertexArray(m.mesh_vao.get());
  auto attribute = [](gl::Buffer& buffer, GLuint location, const std::vector<float>& data) {
    buffer = gl::make_buffer();
    glBindBuffer(GL_ARRAY_BUFFER, buffer.get());
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
    glVertexAttribPointer(location, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(location);
  };
  attribute(m.positions, 0, std::vector<float>(positions.begin(), positions.end()));
  attribute(m.normals, 1, normals);
  attribute(m.albedo, 2, albedo);
  m.indices = gl::make_buffer();
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.indices.get());
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(faces.size_bytes()), faces.data(), GL_STATIC_DRAW);
  glBindVertexArray(0);
  m.index_count = static_cast<GLsizei>(faces.size() / 3 * 3);
  if (std::string e = gl::pending_error(); !e.empty()) return make_error("uploading the mesh: " + e);
  return {};
}

Expected<Image> MeshPhotoRenderer::render(const ViewCamera& camera, const DepthRange& depth,
                                          const MeshPhotoStyle& style) {
  const Intrinsics& k = camera.intrinsics();
  Expected<RenderTarget> target = RenderTarget::create(k.width, k.height);
  if (!target) return target.error();
  target->bind();
  glClearDepth(1.0);
  glClear(GL_DEPTH_BUFFER_BIT);
  Impl& m = *impl_;

  glDisable(GL_DEPTH_TEST);
  glUseProgram(m.sky.get());
  glUniform3f(gl::uniform(m.sky, "top"), style.sky_top[0], style.sky_top[1], style.sky_top[2]);
  glUniform3f(gl::uniform(m.sky, "bottom"), style.sky_bottom[0], style.sky_bottom[1], style.sky_bottom[2]);
  glBindVertexArray(m.empty_vao.get());
  glDrawArrays(GL_TRIANGLES, 0, 3);

  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glUseProgram(m.mesh.get());
  const Eigen::Matrix4f vp =
      (opengl_projection_matrix(k.pinhole(), depth.z_near, depth.z_far) * modelview_matrix(camera)).cast<float>();
  const Eigen::Matrix3f rotation = camera.camera_R_world().cast<float>();
  glUniformMatrix4fv(gl::uniform(m.mesh, "view_projection"), 1, GL_FALSE, vp.data());
  glUniformMatrix3fv(gl::uniform(m.mesh, "camera_R_world"), 1, GL_FALSE, rotation.data());
  glUniform1f(gl::uniform(m.mesh, "period"), style.texture_period);
  glUniform1f(gl::uniform(m.mesh, "ambient"), style.ambient);
  glBindVertexArray(m.mesh_vao.get());
  if (m.index_count > 0) glDrawElements(GL_TRIANGLES, m.index_count, GL_UNSIGNED_INT, nullptr);
  glBindVertexArray(0);
  if (std::string e = gl::pending_error(); !e.empty()) return make_error("rendering the photo: " + e);
  Image photo = target->read_color(3);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return photo;
}

}  // namespace tangible

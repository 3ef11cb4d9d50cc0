#include "tangible/render/photo_view.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "tangible/render/gl_objects.h"
#include "tangible/render/shapes.h"

namespace tangible {

namespace {

// The photo pass: one triangle over the letterbox viewport. Each fragment is an ideal
// (pinhole) photo pixel; the photo is sampled through the lens model, so a distorted photo
// is shown undistorted and lines up with the mesh. The depth of the mesh (the depth pass,
// done once per view) is written with it, so the cursor drawn next is hidden behind surfaces.
constexpr const char* kPhotoVertex = R"(#version 330 core
void main() {
  vec2 p = vec2((gl_VertexID == 1) ? 3.0 : -1.0, (gl_VertexID == 2) ? 3.0 : -1.0);
  gl_Position = vec4(p, 0.0, 1.0);
})";
constexpr const char* kPhotoFragment = R"(#version 330 core
uniform sampler2D photo;
uniform sampler2D mesh_depth;
uniform sampler2D surface_kind;  // the depth pass's colour: 1 the mesh, 0.5 the relief, 0 none
uniform vec2 viewport_origin;
uniform vec2 viewport_size;
uniform vec2 image_size;      // W, H of the intrinsics
uniform vec4 focal_center;    // fx, fy, cx, cy
uniform vec4 distortion;      // k1, k2, p1, p2
uniform vec3 zoom;            // zoom, centre NDC x, y
uniform int tint;
uniform vec3 tint_rgb;
uniform vec3 relief_tint_rgb;
uniform float tint_amount;
uniform vec3 border_rgb;
out vec4 color;
void main() {
  vec2 local = gl_FragCoord.xy - viewport_origin;
  vec2 ndc = 2.0 * local / viewport_size - 1.0;
  vec2 image_ndc = (ndc - (1.0 - zoom.x) * zoom.yz) / zoom.x;
  vec2 ideal = vec2((image_ndc.x + 1.0) * 0.5 * image_size.x, (1.0 - image_ndc.y) * 0.5 * image_size.y);
  vec2 n = (ideal - focal_center.zw) / focal_center.xy;
  float r2 = dot(n, n);
  float radial = 1.0 + distortion.x * r2 + distortion.y * r2 * r2;
  vec2 d = n * radial + vec2(2.0 * distortion.z * n.x * n.y + distortion.w * (r2 + 2.0 * n.x * n.x),
                             2.0 * distortion.w * n.x * n.y + distortion.z * (r2 + 2.0 * n.y * n.y));
  vec2 uv = (d * focal_center.xy + focal_center.zw) / image_size;
  float depth = texelFetch(mesh_depth, ivec2(local), 0).r;
  gl_FragDepth = depth;
  if (uv.x < 0.0 || uv.y < 0.0 || uv.x > 1.0 || uv.y > 1.0) {
    color = vec4(border_rgb, 1.0);
    return;
  }
  vec3 rgb = texture(photo, uv).rgb;
  if (tint != 0 && depth < 1.0) {
    float kind = texelFetch(surface_kind, ivec2(local), 0).r;
    rgb = mix(rgb, kind > 0.75 ? tint_rgb : relief_tint_rgb, tint_amount);
  }
  color = vec4(rgb, 1.0);
})";

// The depth pass: the view's faces, then its relief; the colour says which is nearest.
constexpr const char* kDepthVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 view_projection;
void main() { gl_Position = view_projection * vec4(position, 1.0); })";
constexpr const char* kDepthFragment = R"(#version 330 core
uniform float kind;
out vec4 color;
void main() { color = vec4(kind, 0.0, 0.0, 1.0); })";

// Shaded shapes (cursor, force line, trace balls): a headlight from the camera.
constexpr const char* kShapeVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
uniform mat4 view_projection;
uniform mat4 model;
uniform mat3 camera_R_world;
out vec3 camera_normal;
void main() {
  camera_normal = camera_R_world * normalize(mat3(model) * normal);
  gl_Position = view_projection * model * vec4(position, 1.0);
})";
constexpr const char* kShapeFragment = R"(#version 330 core
in vec3 camera_normal;
uniform vec3 rgb;
out vec4 color;
void main() {
  vec3 n = normalize(camera_normal);
  vec3 to_light = normalize(vec3(-0.35, -0.55, -1.0));  // camera frame: up-left, toward the viewer
  float diffuse = max(dot(n, to_light), 0.0);
  float specular = pow(max(dot(reflect(-to_light, n), vec3(0.0, 0.0, -1.0)), 0.0), 24.0);
  color = vec4(rgb * (0.30 + 0.70 * diffuse) + vec3(0.45 * specular), 1.0);
})";

struct Shape {
  gl::VertexArray vao;
  gl::Buffer vertices, normals, indices;
  GLsizei index_count = 0;
};

Shape upload_shape(const ShapeMesh& mesh) {
  Shape s;
  s.vao = gl::make_vertex_array();
  glBindVertexArray(s.vao.get());
  s.vertices = gl::make_buffer();
  glBindBuffer(GL_ARRAY_BUFFER, s.vertices.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.positions.size() * sizeof(float)), mesh.positions.data(),
               GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  s.normals = gl::make_buffer();
  glBindBuffer(GL_ARRAY_BUFFER, s.normals.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.normals.size() * sizeof(float)), mesh.normals.data(),
               GL_STATIC_DRAW);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(1);
  s.indices = gl::make_buffer();
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, s.indices.get());
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.faces.size() * sizeof(std::uint32_t)),
               mesh.faces.data(), GL_STATIC_DRAW);
  s.index_count = static_cast<GLsizei>(mesh.faces.size());
  glBindVertexArray(0);
  return s;
}

Eigen::Matrix4f to_float(const Eigen::Matrix4d& m) { return m.cast<float>(); }

}  // namespace

PhotoLayout letterbox(std::uint32_t frame_width, std::uint32_t frame_height, std::uint32_t photo_width,
                      std::uint32_t photo_height) {
  PhotoLayout layout;
  const double scale =
      std::min(static_cast<double>(frame_width) / photo_width, static_cast<double>(frame_height) / photo_height);
  layout.width = std::max(1.0, std::round(photo_width * scale));
  layout.height = std::max(1.0, std::round(photo_height * scale));
  layout.x = std::floor((frame_width - layout.width) / 2);
  layout.y = std::floor((frame_height - layout.height) / 2);
  layout.zoom_center_pixel = {photo_width / 2.0, photo_height / 2.0};
  return layout;
}

namespace {
Eigen::Vector2d zoom_center_ndc(const PhotoLayout& l, double photo_width, double photo_height) {
  return {2 * l.zoom_center_pixel.x() / photo_width - 1, 1 - 2 * l.zoom_center_pixel.y() / photo_height};
}
}  // namespace

Eigen::Vector2d PhotoLayout::frame_from_photo(const Eigen::Vector2d& p, double photo_width, double photo_height) const {
  const Eigen::Vector2d image_ndc(2 * p.x() / photo_width - 1, 1 - 2 * p.y() / photo_height);
  const Eigen::Vector2d ndc = zoom * image_ndc + (1 - zoom) * zoom_center_ndc(*this, photo_width, photo_height);
  return {x + (ndc.x() + 1) / 2 * width, y + (1 - ndc.y()) / 2 * height};
}

Eigen::Vector2d PhotoLayout::photo_from_frame(const Eigen::Vector2d& f, double photo_width, double photo_height) const {
  const Eigen::Vector2d ndc(2 * (f.x() - x) / width - 1, 1 - 2 * (f.y() - y) / height);
  const Eigen::Vector2d image_ndc = (ndc - (1 - zoom) * zoom_center_ndc(*this, photo_width, photo_height)) / zoom;
  return {(image_ndc.x() + 1) / 2 * photo_width, (1 - image_ndc.y()) / 2 * photo_height};
}

struct PhotoView::Impl {
  gl::Program photo_program, depth_program, shape_program;
  gl::VertexArray empty_vao;
  gl::VertexArray mesh_vao;
  gl::Buffer mesh_positions, view_indices, all_indices;
  GLsizei view_index_count = 0;
  gl::VertexArray relief_vao;
  gl::Buffer relief_positions, relief_indices;
  GLsizei relief_index_count = 0;
  bool draw_all_faces = false;           // the view's faces are most of the mesh: draw all_indices
  std::span<const std::uint32_t> faces;  // set_mesh's, for building a view's index buffer
  std::uint32_t vertex_count = 0;
  gl::Texture photo;
  std::uint32_t photo_width = 0, photo_height = 0;
  Shape sphere, cylinder;

  ViewCamera camera;
  DepthRange depth;
  Eigen::Matrix4d modelview = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();  // OpenGL's, y up, before the zoom
  bool has_view = false;

  PhotoLayout layout;
  double zoom = 1;
  Eigen::Vector2d zoom_center = Eigen::Vector2d::Zero();
  std::uint32_t frame_width = 0, frame_height = 0;
  bool depth_stale = true;
  gl::Framebuffer depth_framebuffer;
  gl::Texture depth_texture, kind_texture;
  std::uint32_t depth_width = 0, depth_height = 0;
  double depth_pass_ms = 0;
  std::uint64_t depth_passes = 0;
  RenderTarget target;

  // Zoom in NDC (the pixel at the zoom centre stays), then the view's projection and pose.
  Eigen::Matrix4d view_projection() const {
    const Eigen::Vector2d c = zoom_center_ndc(layout, camera.intrinsics().width, camera.intrinsics().height);
    Eigen::Matrix4d z = Eigen::Matrix4d::Identity();
    z(0, 0) = zoom;
    z(1, 1) = zoom;
    z(0, 3) = (1 - zoom) * c.x();
    z(1, 3) = (1 - zoom) * c.y();
    return z * projection * modelview;
  }

  Status render_depth();
  void draw_shape(const Shape& shape, const Eigen::Matrix4f& model, const Eigen::Vector3f& rgb);
};

PhotoView::PhotoView(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PhotoView::PhotoView(PhotoView&&) noexcept = default;
PhotoView& PhotoView::operator=(PhotoView&&) noexcept = default;
PhotoView::~PhotoView() = default;

Expected<PhotoView> PhotoView::create() {
  auto impl = std::make_unique<Impl>();
  Expected<gl::Program> photo = gl::make_program("photo", kPhotoVertex, kPhotoFragment);
  if (!photo) return photo.error();
  Expected<gl::Program> depth = gl::make_program("depth", kDepthVertex, kDepthFragment);
  if (!depth) return depth.error();
  Expected<gl::Program> shape = gl::make_program("shape", kShapeVertex, kShapeFragment);
  if (!shape) return shape.error();
  impl->photo_program = std::move(*photo);
  impl->depth_program = std::move(*depth);
  impl->shape_program = std::move(*shape);
  impl->empty_vao = gl::make_vertex_array();
  impl->sphere = upload_shape(make_unit_sphere());
  impl->cylinder = upload_shape(make_unit_cylinder());
  if (std::string e = gl::pending_error(); !e.empty()) return make_error("setting up the photo view: " + e);
  return PhotoView(std::move(impl));
}

Status PhotoView::set_mesh(std::span<const float> positions, std::span<const std::uint32_t> faces) {
  Impl& m = *impl_;
  m.mesh_vao = gl::make_vertex_array();
  glBindVertexArray(m.mesh_vao.get());
  m.mesh_positions = gl::make_buffer();
  glBindBuffer(GL_ARRAY_BUFFER, m.mesh_positions.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(positions.size_bytes()), positions.data(), GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  m.view_indices = gl::make_buffer();
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.view_indices.get());
  glBindVertexArray(0);
  // All faces, once: a view that sees most of the mesh draws these (the rasterizer's clipping
  // leaves exactly the view's faces), so switching to it uploads nothing.
  m.all_indices = gl::make_buffer();
  glBindBuffer(GL_COPY_WRITE_BUFFER, m.all_indices.get());
  glBufferData(GL_COPY_WRITE_BUFFER, static_cast<GLsizeiptr>(faces.size_bytes()), faces.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_COPY_WRITE_BUFFER, 0);
  m.faces = faces;
  m.vertex_count = static_cast<std::uint32_t>(positions.size() / 3);
  m.view_index_count = 0;
  m.depth_stale = true;
  if (std::string e = gl::pending_error(); !e.empty()) return make_error("uploading the mesh: " + e);
  return {};
}

Status PhotoView::set_view(const Image& photo, const ViewCamera& camera, const DepthRange& depth,
                           std::span<const FaceId> view_faces) {
  Impl& m = *impl_;
  if (photo.empty() || (photo.channels != 3 && photo.channels != 4)) return make_error("the view's photo is empty");
  // The view's clipped mesh (Sec. 3.1: only what the view sees). When it is most of the mesh,
  // the whole index buffer is drawn instead: clipping to the frustum leaves the same pixels.
  for (const FaceId f : view_faces) {
    if (std::size_t{f} * 3 + 2 >= m.faces.size()) return make_error("a view face id is outside the mesh");
  }
  m.draw_all_faces = 2 * view_faces.size() > m.faces.size() / 3;
  if (m.draw_all_faces) {
    m.view_index_count = static_cast<GLsizei>(m.faces.size() / 3 * 3);
  } else {
    std::vector<std::uint32_t> indices(view_faces.size() * 3);
    for (std::size_t i = 0; i < view_faces.size(); ++i) {
      const std::size_t f = view_faces[i];
      indices[3 * i] = m.faces[3 * f];
      indices[3 * i + 1] = m.faces[3 * f + 1];
      indices[3 * i + 2] = m.faces[3 * f + 2];
    }
    glBindVertexArray(m.mesh_vao.get());
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.view_indices.get());
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(std::uint32_t)),
                 indices.data(), GL_STATIC_DRAW);
    glBindVertexArray(0);
    m.view_index_count = static_cast<GLsizei>(indices.size());
  }

  if (!m.photo.get()) m.photo = gl::make_texture();
  glBindTexture(GL_TEXTURE_2D, m.photo.get());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, static_cast<GLsizei>(photo.width), static_cast<GLsizei>(photo.height), 0,
               photo.channels == 4 ? GL_RGBA : GL_RGB, GL_UNSIGNED_BYTE, photo.pixels.data());
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glBindTexture(GL_TEXTURE_2D, 0);
  m.photo_width = photo.width;
  m.photo_height = photo.height;

  m.camera = camera;
  m.depth = depth;
  m.modelview = modelview_matrix(camera);
  m.projection = opengl_projection_matrix(camera.intrinsics(), depth.z_near, depth.z_far);
  m.has_view = true;
  m.relief_index_count = 0;
  m.zoom = 1;
  m.zoom_center = {camera.intrinsics().width / 2, camera.intrinsics().height / 2};
  m.depth_stale = true;
  if (std::string e = gl::pending_error(); !e.empty()) return make_error("uploading the view: " + e);
  return {};
}

Status PhotoView::set_relief(std::span<const float> positions, std::span<const std::uint32_t> faces) {
  Impl& m = *impl_;
  if (!m.has_view) return make_error("set_relief before any view");
  m.relief_index_count = 0;
  m.depth_stale = true;
  if (faces.empty()) return {};
  if (positions.size() % 3 != 0 || faces.size() % 3 != 0) return make_error("the relief's arrays are not triples");
  const std::size_t vertices = positions.size() / 3;
  double farthest = m.depth.z_far;
  std::vector<bool> used(vertices, false);
  for (const std::uint32_t v : faces) {
    if (v >= vertices) return make_error("a relief face names a missing vertex");
    used[v] = true;
  }
  for (std::size_t v = 0; v < vertices; ++v)
    if (used[v]) {
      const Vec3d p(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
      farthest = std::max(farthest, m.camera.camera_from_world(p).z());
    }
  if (!m.relief_vao.get()) {
    m.relief_vao = gl::make_vertex_array();
    m.relief_positions = gl::make_buffer();
    m.relief_indices = gl::make_buffer();
  }
  glBindVertexArray(m.relief_vao.get());
  glBindBuffer(GL_ARRAY_BUFFER, m.relief_positions.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(positions.size_bytes()), positions.data(), GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.relief_indices.get());
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(faces.size_bytes()), faces.data(), GL_STATIC_DRAW);
  glBindVertexArray(0);
  m.relief_index_count = static_cast<GLsizei>(faces.size());
  // Far a little beyond the relief's farthest point, so none of it is clipped.
  m.projection =
      opengl_projection_matrix(m.camera.intrinsics(), m.depth.z_near, std::max(m.depth.z_far, farthest * 1.01));
  if (std::string e = gl::pending_error(); !e.empty()) return make_error("uploading the relief: " + e);
  return {};
}

void PhotoView::set_zoom(double zoom, const Eigen::Vector2d& center_pixel) {
  Impl& m = *impl_;
  const double z = std::max(zoom, 1.0);
  if (z == m.zoom && center_pixel == m.zoom_center) return;
  m.zoom = z;
  m.zoom_center = center_pixel;
  m.depth_stale = true;
}

Status PhotoView::Impl::render_depth() {
  const auto start = std::chrono::steady_clock::now();
  const auto w = static_cast<std::uint32_t>(layout.width), h = static_cast<std::uint32_t>(layout.height);
  if (w != depth_width || h != depth_height || !depth_framebuffer.get()) {
    depth_texture = gl::make_texture();
    glBindTexture(GL_TEXTURE_2D, depth_texture.get());
    glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, static_cast<GLsizei>(w), static_cast<GLsizei>(h), 0,
                 GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    kind_texture = gl::make_texture();
    glBindTexture(GL_TEXTURE_2D, kind_texture.get());
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, static_cast<GLsizei>(w), static_cast<GLsizei>(h), 0, GL_RED, GL_UNSIGNED_BYTE,
                 nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glBindTexture(GL_TEXTURE_2D, 0);
    depth_framebuffer = gl::make_framebuffer();
    glBindFramebuffer(GL_FRAMEBUFFER, depth_framebuffer.get());
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth_texture.get(), 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, kind_texture.get(), 0);
    glDrawBuffer(GL_COLOR_ATTACHMENT0);
    glReadBuffer(GL_NONE);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      return make_error("the driver cannot make a depth framebuffer");
    }
    depth_width = w;
    depth_height = h;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, depth_framebuffer.get());
  glViewport(0, 0, static_cast<GLsizei>(w), static_cast<GLsizei>(h));
  glClearDepth(1.0);
  glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  glClear(GL_DEPTH_BUFFER_BIT | GL_COLOR_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glUseProgram(depth_program.get());
  const Eigen::Matrix4f vp = to_float(view_projection());
  glUniformMatrix4fv(gl::uniform(depth_program, "view_projection"), 1, GL_FALSE, vp.data());
  glUniform1f(gl::uniform(depth_program, "kind"), 1.0f);
  glBindVertexArray(mesh_vao.get());
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, draw_all_faces ? all_indices.get() : view_indices.get());
  if (view_index_count > 0) glDrawElements(GL_TRIANGLES, view_index_count, GL_UNSIGNED_INT, nullptr);
  if (relief_index_count > 0) {
    glUniform1f(gl::uniform(depth_program, "kind"), 0.5f);
    glBindVertexArray(relief_vao.get());
    glDrawElements(GL_TRIANGLES, relief_index_count, GL_UNSIGNED_INT, nullptr);
  }
  glBindVertexArray(0);
  glFinish();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  depth_pass_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  ++depth_passes;
  depth_stale = false;
  if (std::string e = gl::pending_error(); !e.empty()) return make_error("the depth pass: " + e);
  return {};
}

void PhotoView::Impl::draw_shape(const Shape& shape, const Eigen::Matrix4f& model, const Eigen::Vector3f& rgb) {
  glUniformMatrix4fv(gl::uniform(shape_program, "model"), 1, GL_FALSE, model.data());
  glUniform3f(gl::uniform(shape_program, "rgb"), rgb.x(), rgb.y(), rgb.z());
  glBindVertexArray(shape.vao.get());
  glDrawElements(GL_TRIANGLES, shape.index_count, GL_UNSIGNED_INT, nullptr);
}

namespace {
// A cylinder of `radius` from `from` along `vector`.
Eigen::Matrix4f line_model(const Vec3f& from, const Vec3f& vector, float radius) {
  const float length = vector.norm();
  const Vec3f z = vector / length;
  const Vec3f helper = std::abs(z.x()) < 0.9f ? Vec3f::UnitX() : Vec3f::UnitY();
  const Vec3f x = z.cross(helper).normalized();
  const Vec3f y = z.cross(x);
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<3, 1>(0, 0) = x * radius;
  m.block<3, 1>(0, 1) = y * radius;
  m.block<3, 1>(0, 2) = z * length;
  m.block<3, 1>(0, 3) = from;
  return m;
}
Eigen::Matrix4f ball_model(const Vec3f& center, float radius) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.topLeftCorner<3, 3>() *= radius;
  m.block<3, 1>(0, 3) = center;
  return m;
}
}  // namespace

Status PhotoView::compose(std::uint32_t width, std::uint32_t height, const CursorDraw& cursor,
                          std::span<const TraceMarker> trace, const FrameStyle& style) {
  Impl& m = *impl_;
  if (!m.has_view) return make_error("no view to draw");
  if (width != m.frame_width || height != m.frame_height) {
    Expected<RenderTarget> target = RenderTarget::create(width, height);
    if (!target) return target.error();
    m.target = std::move(*target);
    m.frame_width = width;
    m.frame_height = height;
    m.depth_stale = true;
  }
  const auto& k = m.camera.intrinsics();
  PhotoLayout layout =
      letterbox(width, height, static_cast<std::uint32_t>(k.width), static_cast<std::uint32_t>(k.height));
  layout.zoom = m.zoom;
  layout.zoom_center_pixel = m.zoom_center;
  m.layout = layout;
  if (m.depth_stale) {
    if (Status s = m.render_depth(); !s) return s;
  }

  m.target.bind();
  glDisable(GL_SCISSOR_TEST);
  glClearColor(style.border_rgb.x(), style.border_rgb.y(), style.border_rgb.z(), 1.0f);
  glClearDepth(1.0);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  const auto vx = static_cast<GLint>(layout.x);
  const auto vy = static_cast<GLint>(height - layout.y - layout.height);  // GL: bottom-left origin
  glViewport(vx, vy, static_cast<GLsizei>(layout.width), static_cast<GLsizei>(layout.height));

  // The photo with the mesh's depth.
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_ALWAYS);
  glUseProgram(m.photo_program.get());
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, m.photo.get());
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, m.depth_texture.get());
  glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_2D, m.kind_texture.get());
  const gl::Program& pp = m.photo_program;
  glUniform1i(gl::uniform(pp, "photo"), 0);
  glUniform1i(gl::uniform(pp, "mesh_depth"), 1);
  glUniform1i(gl::uniform(pp, "surface_kind"), 2);
  glUniform2f(gl::uniform(pp, "viewport_origin"), static_cast<float>(vx), static_cast<float>(vy));
  glUniform2f(gl::uniform(pp, "viewport_size"), static_cast<float>(layout.width), static_cast<float>(layout.height));
  glUniform2f(gl::uniform(pp, "image_size"), static_cast<float>(k.width), static_cast<float>(k.height));
  glUniform4f(gl::uniform(pp, "focal_center"), static_cast<float>(k.fx), static_cast<float>(k.fy),
              static_cast<float>(k.cx), static_cast<float>(k.cy));
  glUniform4f(gl::uniform(pp, "distortion"), static_cast<float>(k.distortion[0]), static_cast<float>(k.distortion[1]),
              static_cast<float>(k.distortion[2]), static_cast<float>(k.distortion[3]));
  const Eigen::Vector2d c = zoom_center_ndc(layout, k.width, k.height);
  glUniform3f(gl::uniform(pp, "zoom"), static_cast<float>(m.zoom), static_cast<float>(c.x()),
              static_cast<float>(c.y()));
  glUniform1i(gl::uniform(pp, "tint"), style.tint_tangible ? 1 : 0);
  glUniform3f(gl::uniform(pp, "tint_rgb"), style.tint_rgb.x(), style.tint_rgb.y(), style.tint_rgb.z());
  glUniform3f(gl::uniform(pp, "relief_tint_rgb"), style.relief_tint_rgb.x(), style.relief_tint_rgb.y(),
              style.relief_tint_rgb.z());
  glUniform1f(gl::uniform(pp, "tint_amount"), style.tint_amount);
  glUniform3f(gl::uniform(pp, "border_rgb"), style.border_rgb.x(), style.border_rgb.y(), style.border_rgb.z());
  glBindVertexArray(m.empty_vao.get());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_2D, 0);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, 0);

  // The cursor and its lines: hidden where the mesh is nearer (GL_LEQUAL), and not clipped by
  // near/far (depth clamp), so a cursor in front of the nearest surface still shows. They do
  // write depth, so they hide each other correctly (a ball's far side, a line inside the
  // ball); the mesh's depth is rewritten by the photo pass every frame, so nothing is lost.
  glDepthFunc(GL_LEQUAL);
  glDepthMask(GL_TRUE);
  glEnable(GL_DEPTH_CLAMP);
  glUseProgram(m.shape_program.get());
  const Eigen::Matrix4f vp = to_float(m.view_projection());
  const Eigen::Matrix3f rotation = m.camera.camera_R_world().cast<float>();
  glUniformMatrix4fv(gl::uniform(m.shape_program, "view_projection"), 1, GL_FALSE, vp.data());
  glUniformMatrix3fv(gl::uniform(m.shape_program, "camera_R_world"), 1, GL_FALSE, rotation.data());
  const float line_radius = 0.22f * cursor.radius_world;
  for (const TraceMarker& t : trace) {
    m.draw_shape(m.sphere, ball_model(t.position_world, 0.45f * cursor.radius_world), style.trace_rgb);
    const Vec3f line = t.force_world_N * cursor.line_world_per_N;
    if (line.norm() > 1e-6f * cursor.radius_world) {
      m.draw_shape(m.cylinder, line_model(t.position_world, line, 0.6f * line_radius), style.force_rgb);
    }
  }
  if (cursor.visible) {
    m.draw_shape(m.sphere, ball_model(cursor.proxy_world, cursor.radius_world),
                 cursor.contact ? style.cursor_contact_rgb : style.cursor_free_rgb);
    const Vec3f line = cursor.force_world_N * cursor.line_world_per_N;
    if (cursor.contact && line.norm() > 1e-6f * cursor.radius_world) {
      m.draw_shape(m.cylinder, line_model(cursor.proxy_world, line, line_radius), style.force_rgb);
    }
  }
  glBindVertexArray(0);
  glDisable(GL_DEPTH_CLAMP);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
  glViewport(0, 0, static_cast<GLsizei>(width), static_cast<GLsizei>(height));
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (std::string e = gl::pending_error(); !e.empty()) return make_error("drawing the frame: " + e);
  return {};
}

const RenderTarget& PhotoView::target() const { return impl_->target; }
const PhotoLayout& PhotoView::layout() const { return impl_->layout; }
double PhotoView::last_depth_pass_ms() const { return impl_->depth_pass_ms; }
std::uint64_t PhotoView::depth_passes() const { return impl_->depth_passes; }

std::optional<Eigen::Vector2d> PhotoView::frame_pixel_of(const Vec3d& world) const {
  const Impl& m = *impl_;
  const Eigen::Vector4d clip = m.view_projection() * world.homogeneous();
  if (!(clip.w() > 0)) return std::nullopt;
  const Eigen::Vector2d ndc = clip.head<2>() / clip.w();
  const PhotoLayout& l = m.layout;
  return Eigen::Vector2d(l.x + (ndc.x() + 1) / 2 * l.width, l.y + (1 - ndc.y()) / 2 * l.height);
}

std::optional<double> PhotoView::mesh_depth_at(const Eigen::Vector2d& frame_pixel) const {
  const Impl& m = *impl_;
  const double lx = frame_pixel.x() - m.layout.x, ly = frame_pixel.y() - m.layout.y;
  if (!m.depth_framebuffer.get() || lx < 0 || ly < 0 || lx >= m.depth_width || ly >= m.depth_height)
    return std::nullopt;
  float d = 1.0f;
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.depth_framebuffer.get());
  glReadPixels(static_cast<GLint>(lx), static_cast<GLint>(m.depth_height - 1 - static_cast<std::uint32_t>(ly)), 1, 1,
               GL_DEPTH_COMPONENT, GL_FLOAT, &d);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  if (!(d < 1.0f)) return std::nullopt;
  // Window depth -> NDC z -> camera z (clip w = camera z; the zoom leaves z alone).
  const double ndc_z = 2.0 * d - 1.0;
  const double a = m.projection(2, 2), b = m.projection(2, 3);
  return b / (ndc_z - a);
}

}  // namespace tangible

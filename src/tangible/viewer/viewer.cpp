#include "tangible/viewer/viewer.h"

#include <epoxy/gl.h>
// GLFW after epoxy, which provides the GL declarations.
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "tangible/devices/mouse_device.h"
#include "tangible/haptics/servo_loop.h"
#include "tangible/haptics/trace_writer.h"
#include "tangible/io/image.h"
#include "tangible/render/photo_view.h"
#include "tangible/render/scene_frame.h"
#include "tangible/scene/upright.h"
#include "tangible/scene/view_prefetcher.h"

namespace tangible {

namespace {

std::string g_glfw_error;  // the last GLFW error (GLFW reports through a global callback)
extern "C" void on_glfw_error(int code, const char* text) {
  g_glfw_error = fmt::format("{} (GLFW error 0x{:x})", text, code);
}

double elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

const char* kind_name(PrimitiveKind kind) {
  switch (kind) {
    case PrimitiveKind::kFace: return "face";
    case PrimitiveKind::kEdge: return "edge";
    case PrimitiveKind::kVertex: return "vertex";
    default: return "none";
  }
}

constexpr double kZoomStep = 1.25;
constexpr double kMaxZoom = 16.0;
constexpr float kWheelDepthMm = 2.0f;

}  // namespace

struct Viewer::Impl {
  SceneSession session;  // moved in by open()
  // Builds the views the arrow keys lead to next, while the user is on this one.
  std::unique_ptr<ViewPrefetcher> prefetcher;
  ViewerOptions options;
  std::unique_ptr<Device> device;
  MouseDevice* mouse = nullptr;
  std::unique_ptr<ServoLoop> loop;
  std::unique_ptr<TraceWriter> writer;  // always one: counting only, or recording to a file
  GLFWwindow* window = nullptr;
  bool imgui_ready = false;
  std::unique_ptr<PhotoView> photo_view;
  ViewState state;
  SurfaceDepthMm surface;  // where the view's surface lies in device mm (the panel)
  ViewerStatus status;
  FrameStyle style;
  ForceParams force;
  double cursor_radius_mm = kCursorRadiusMm;
  std::vector<TraceMarker> markers;  // the recording's overlay, 20 Hz
  std::int64_t next_marker_ns = 0;
  double pending_switch_ms = -1;  // a view change whose depth pass is still to come
  std::uint64_t depth_passes_seen = 0;
  std::uint32_t screenshot_count = 0, trace_count = 0;
  double pointer_x = -1, pointer_y = -1;
  bool close_requested = false;

  explicit Impl(SceneSession s) : session(std::move(s)) {}
  ~Impl() {
    prefetcher.reset();  // before the session it builds views of
    if (loop) loop->stop();
    if (writer) (void)writer->finish();
    if (imgui_ready) {
      ImGui_ImplOpenGL3_Shutdown();
      ImGui_ImplGlfw_Shutdown();
      ImGui::DestroyContext();
    }
    photo_view.reset();  // its GL objects go while the context is still alive
    if (window) glfwDestroyWindow(window);
    glfwTerminate();
  }

  void publish_world() { loop->publish(std::make_unique<ServoWorld>(state.model, state.mapping, force)); }
  Status select(std::uint32_t view, double zoom, std::optional<Eigen::Vector2d> pixel);
  void start_writer(const std::string& path) {
    writer = std::make_unique<TraceWriter>(*loop->trace(), TraceWriterOptions{path, nullptr, 5});
    writer->start();
  }
  std::string next_name(const char* stem, const char* extension, std::uint32_t& counter) const {
    for (;;) {
      const std::filesystem::path p =
          std::filesystem::path(options.output_dir) / fmt::format("{}-{:03}{}", stem, ++counter, extension);
      if (!std::filesystem::exists(p)) return p.string();
    }
  }
  // Where the proxy is on the photo now (ideal pixel), if in front of the camera.
  std::optional<Eigen::Vector2d> proxy_pixel() const {
    const ServoSnapshot s = loop->state().read();
    if (s.generation == 0) return std::nullopt;
    const ViewCamera& camera = state.setup->camera;
    const Vec3d c = camera.camera_from_world(Vec3d(s.proxy[0], s.proxy[1], s.proxy[2]));
    if (!(c.z() > 0)) return std::nullopt;
    const Eigen::Vector2d p = camera.ideal_pixel_from_camera(c);
    if (!camera.in_image(p)) return std::nullopt;
    return p;
  }
  void draw_panel();
};

Status Viewer::Impl::select(std::uint32_t view, double zoom, std::optional<Eigen::Vector2d> pixel) {
  const auto start = std::chrono::steady_clock::now();
  const bool new_view = view != status.view;
  Expected<ViewState> next = session.select_view(view, zoom, pixel);
  if (!next) return next.error();
  status.setup_ms = elapsed_ms(start);
  if (new_view) {
    const View& v = session.scene().views[view];
    if (v.image_path.empty()) return Error{session.scene().folder, {}, "view " + v.name + " has no photo"};
    const auto decode_start = std::chrono::steady_clock::now();
    Expected<Image> photo = read_view_photo(v);
    if (!photo) return photo.error();
    status.decode_ms = elapsed_ms(decode_start);
    const auto upload_start = std::chrono::steady_clock::now();
    const ViewSetup& setup = *next->setup;
    if (Status s = photo_view->set_view(*photo, setup.camera, setup.depth, setup.faces); !s) return s;
    if (next->relief_mesh) {
      if (Status s = photo_view->set_relief(next->relief_mesh->positions, next->relief_mesh->faces); !s) return s;
    }
    status.upload_ms = elapsed_ms(upload_start);
    markers.clear();
    ++status.view_switches;
  }
  const Intrinsics& k = next->setup->camera.intrinsics();
  photo_view->set_zoom(zoom, pixel.value_or(Eigen::Vector2d(k.width / 2.0, k.height / 2.0)));
  state = std::move(*next);
  surface = surface_depth_at_center(state.workspace, state.setup->center_points);
  status.view = view;
  status.zoom = zoom;
  const auto world_start = std::chrono::steady_clock::now();
  publish_world();
  status.world_ms = elapsed_ms(world_start);
  pending_switch_ms = elapsed_ms(start);
  if (new_view && prefetcher) {
    const Walkthrough& walk = session.walkthrough();
    std::vector<std::uint32_t> neighbours;
    for (const std::uint32_t v : {walk.next(view), walk.previous(view), walk.row_above(view), walk.row_below(view)})
      if (v != view && v != kInvalidId && std::find(neighbours.begin(), neighbours.end(), v) == neighbours.end())
        neighbours.push_back(v);
    prefetcher->want(neighbours);
  }
  return {};
}

Viewer::Viewer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Viewer::~Viewer() = default;

Expected<std::unique_ptr<Viewer>> Viewer::open(SceneSession session, std::unique_ptr<Device> device,
                                               const ViewerOptions& options) {
  auto impl = std::make_unique<Impl>(std::move(session));
  impl->prefetcher = std::make_unique<ViewPrefetcher>(impl->session);
  impl->options = options;
  impl->force = options.force;
  impl->cursor_radius_mm = options.cursor_radius_mm;
  impl->device = std::move(device);
  impl->mouse = dynamic_cast<MouseDevice*>(impl->device.get());
  glfwSetErrorCallback(on_glfw_error);
  if (glfwInit() == GLFW_FALSE) {
    return make_error("cannot open a window: " + (g_glfw_error.empty() ? std::string("no display") : g_glfw_error) +
                      " (no display? run under xvfb-run, or use tangible render / tangible run for headless work)");
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, options.visible ? GLFW_TRUE : GLFW_FALSE);
  const std::string title = "tangible: " + session.scene().folder;
  impl->window = glfwCreateWindow(static_cast<int>(options.window_width), static_cast<int>(options.window_height),
                                  title.c_str(), nullptr, nullptr);
  if (impl->window == nullptr) return make_error("cannot open an OpenGL 3.3 core window: " + g_glfw_error);
  glfwMakeContextCurrent(impl->window);
  glfwSwapInterval(options.vsync ? 1 : 0);

  Expected<PhotoView> photo_view = PhotoView::create();
  if (!photo_view) return photo_view.error();
  impl->photo_view = std::make_unique<PhotoView>(std::move(*photo_view));
  const HapticMesh& mesh = impl->session.model()->mesh;
  if (Status s = impl->photo_view->set_mesh(mesh.arrays().positions, mesh.arrays().faces); !s) return s.error();

  ServoConfig config;
  config.realtime = options.realtime;
  impl->loop = std::make_unique<ServoLoop>(*impl->device, config);
  const std::uint32_t first = options.first_view != kInvalidId ? options.first_view : impl->session.first_view();
  if (Status s = impl->select(first, 1.0, std::nullopt); !s) return s.error();
  if (Status s = impl->loop->start(); !s) return s.error();
  impl->start_writer({});

  // Our callbacks first: ImGui's backend chains to them.
  glfwSetWindowUserPointer(impl->window, impl.get());
  auto viewer = std::unique_ptr<Viewer>(new Viewer(std::move(impl)));
  Impl& m = *viewer->impl_;
  glfwSetWindowUserPointer(m.window, viewer.get());
  glfwSetKeyCallback(m.window, [](GLFWwindow* w, int key, int, int action, int mods) {
    if (ImGui::GetCurrentContext() != nullptr && ImGui::GetIO().WantCaptureKeyboard) return;
    static_cast<Viewer*>(glfwGetWindowUserPointer(w))->on_key(key, action, mods);
  });
  glfwSetScrollCallback(m.window, [](GLFWwindow* w, double, double dy) {
    if (ImGui::GetCurrentContext() != nullptr && ImGui::GetIO().WantCaptureMouse) return;
    const bool ctrl =
        glfwGetKey(w, GLFW_KEY_LEFT_CONTROL) == GLFW_PRESS || glfwGetKey(w, GLFW_KEY_RIGHT_CONTROL) == GLFW_PRESS;
    static_cast<Viewer*>(glfwGetWindowUserPointer(w))->on_scroll(dy, ctrl);
  });
  glfwSetCursorPosCallback(m.window, [](GLFWwindow* w, double x, double y) {
    static_cast<Viewer*>(glfwGetWindowUserPointer(w))->on_pointer(x, y);
  });
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini written into the user's folder
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(m.window, true);
  ImGui_ImplOpenGL3_Init("#version 330");
  m.imgui_ready = true;
  return viewer;
}

Status Viewer::frame() {
  Impl& m = *impl_;
  const auto start = std::chrono::steady_clock::now();
  glfwPollEvents();
  if (glfwWindowShouldClose(m.window)) m.close_requested = true;

  const ServoSnapshot s = m.loop->state().read();
  // The recording's overlay: one marker per 50 ms of servo time (Fig. 13).
  if (m.status.recording && s.generation != 0 && s.time_ns >= m.next_marker_ns) {
    m.markers.push_back(
        {Vec3f(s.proxy[0], s.proxy[1], s.proxy[2]), Vec3f(s.force_world_N[0], s.force_world_N[1], s.force_world_N[2])});
    m.next_marker_ns = s.time_ns + static_cast<std::int64_t>(1e9 / kTraceMarkerHz);
  }
  CursorDraw cursor = cursor_in_workspace(m.state.workspace, Vec3f(s.proxy[0], s.proxy[1], s.proxy[2]),
                                          Vec3f(s.force_world_N[0], s.force_world_N[1], s.force_world_N[2]), s.contact,
                                          m.cursor_radius_mm);
  cursor.visible = m.status.cursor_shown && s.generation == m.loop->acknowledged_generation() && s.generation != 0;
  int width = 0, height = 0;
  glfwGetFramebufferSize(m.window, &width, &height);
  if (width > 0 && height > 0) {
    const auto w = static_cast<std::uint32_t>(width), h = static_cast<std::uint32_t>(height);
    if (Status st = m.photo_view->compose(w, h, cursor, m.markers, m.style); !st) return st;
    if (m.photo_view->depth_passes() != m.depth_passes_seen) {
      m.depth_passes_seen = m.photo_view->depth_passes();
      m.status.depth_pass_ms = m.photo_view->last_depth_pass_ms();
      if (m.pending_switch_ms >= 0) m.status.view_switch_ms = m.pending_switch_ms + m.status.depth_pass_ms;
      m.pending_switch_ms = -1;
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m.photo_view->target().framebuffer());
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, width, height);
  }
  if (m.options.panel) {
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    m.draw_panel();
    ImGui::Render();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  }
  glfwSwapBuffers(m.window);
  ++m.status.frames;
  m.status.frame_ms = elapsed_ms(start);
  return {};
}

void Viewer::Impl::draw_panel() {
  const ServoSnapshot s = loop->state().read();
  const LiveTiming live = loop->live_timing();
  const Scene& scene = session.scene();
  const View& v = scene.views[status.view];
  ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowBgAlpha(0.8f);
  ImGui::Begin("tangible", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
  const std::uint32_t row = session.walkthrough().row_of(status.view);
  ImGui::Text("view %u/%zu  \"%s\"  (id %u, row %u)", status.view + 1, scene.views.size(), v.name.c_str(), v.id, row);
  ImGui::Text("mesh %u faces, %u in view (haptics: %s)", session.model()->mesh.face_count(),
              static_cast<std::uint32_t>(state.setup->faces.size()), to_string(state.haptics));
  if (state.relief) {
    ImGui::Text("relief %ux%u behind it, %u faces (%s; T tints the mesh blue, the relief orange)", state.relief->width,
                state.relief->height, state.relief_faces, to_string(session.options().relief));
  }
  ImGui::Text("zoom %.2fx   scale %.3f mm per unit", status.zoom, state.workspace.mm_per_world_unit());
  const Vec3d box = state.workspace.device_box().size_mm;
  ImGui::Text("device box %.0f x %.0f x %.0f mm (%s)   stiffness %.2f N/mm   max %.1f N", box.x(), box.y(), box.z(),
              options.box_source.c_str(), static_cast<double>(force.stiffness_N_per_mm),
              static_cast<double>(force.max_force_N));
  if (surface.vertices > 0)
    ImGui::Text("surface at the centre: device z %.1f (nearest) %.1f (median) %.1f (farthest) mm", surface.nearest,
                surface.median, surface.farthest);
  ImGui::Separator();
  ImGui::Text("haptic rate %.1f Hz   tick p99 %.1f us   max %.1f us", live.rate_hz,
              static_cast<double>(live.cost_p99_ns) / 1000.0, static_cast<double>(live.cost_max_ns) / 1000.0);
  ImGui::Text("late >100 us: %llu   >1 ms: %llu", static_cast<unsigned long long>(live.late_100us),
              static_cast<unsigned long long>(live.late_1ms));
  const float force_N = Vec3f(s.force_device_N[0], s.force_device_N[1], s.force_device_N[2]).norm();
  ImGui::TextColored(s.contact ? ImVec4(1.0f, 0.78f, 0.1f, 1) : ImVec4(0.8f, 0.8f, 0.8f, 1), "%s  primitive: %s %s",
                     s.contact ? "IN CONTACT" : "free", kind_name(s.primitive_kind),
                     s.primitive_id == kInvalidId ? "" : std::to_string(s.primitive_id).c_str());
  ImGui::Text("force %.2f N", static_cast<double>(force_N));
  // The depth gauge: how far the cursor is from the surface under it (mm at the device).
  const Vec3f proxy(s.proxy[0], s.proxy[1], s.proxy[2]), hip(s.hip[0], s.hip[1], s.hip[2]);
  double gap_mm = 0;
  bool gap_known = false;
  if (s.contact) {
    gap_mm = -static_cast<double>((hip - proxy).norm()) * state.workspace.mm_per_world_unit();
    gap_known = true;
  } else if (std::optional<Eigen::Vector2d> px = photo_view->frame_pixel_of(proxy.cast<double>())) {
    if (std::optional<double> z = photo_view->mesh_depth_at(*px)) {
      const double cursor_z = state.setup->camera.camera_from_world(proxy.cast<double>()).z();
      gap_mm = (*z - cursor_z) * state.workspace.mm_per_world_unit();
      gap_known = true;
    }
  }
  if (gap_known) {
    const float fraction = static_cast<float>(std::clamp(0.5 + gap_mm / 40.0, 0.0, 1.0));
    ImGui::ProgressBar(
        fraction, ImVec2(220, 0),
        fmt::format("{} {:.1f} mm", gap_mm >= 0 ? "above surface" : "pressed", std::abs(gap_mm)).c_str());
  } else {
    ImGui::TextDisabled("no surface under the cursor");
  }
  ImGui::Separator();
  bool changed = false;
  changed |= ImGui::SliderFloat("stiffness N/mm", &force.stiffness_N_per_mm, 0.05f, 1.0f);
  changed |= ImGui::SliderFloat("static friction", &force.static_friction, 0.0f, 1.0f);
  changed |= ImGui::SliderFloat("dynamic friction", &force.dynamic_friction, 0.0f, 1.0f);
  changed |= ImGui::SliderFloat("force rate limit N/ms", &force.max_force_rate_N_per_ms, 0.0f, 3.3f, "%.2f (0: off)");
  for (const char* name : {"god-object", "smooth", "paper"}) {
    if (name[0] != 'g') ImGui::SameLine();
    if (ImGui::Button(name)) changed |= ForceParams::from_name(name, force);
  }
  if (changed) {
    force.dynamic_friction = std::min(force.dynamic_friction, force.static_friction);
    publish_world();
  }
  ImGui::Separator();
  ImGui::Text("frame %.1f ms   view switch %.0f ms (depth pass %.0f ms)", status.frame_ms, status.view_switch_ms,
              status.depth_pass_ms);
  ImGui::Checkbox("tint tangible (T)", &style.tint_tangible);
  status.tint = style.tint_tangible;
  ImGui::Text("%s", status.recording ? "recording trace (R stops)" : "R records a trace, P saves a screenshot");
  if (!status.last_screenshot.empty()) ImGui::TextDisabled("saved %s", status.last_screenshot.c_str());
  if (!status.last_trace.empty()) ImGui::TextDisabled("wrote %s", status.last_trace.c_str());
  ImGui::End();
}

bool Viewer::should_close() const { return impl_->close_requested; }
void Viewer::request_close() { impl_->close_requested = true; }

void Viewer::on_key(int key, int action, int mods) {
  (void)mods;
  if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
  Impl& m = *impl_;
  const Walkthrough& walk = m.session.walkthrough();
  Status result;
  switch (key) {
    case GLFW_KEY_RIGHT: result = show_view(walk.next(m.status.view)); break;
    case GLFW_KEY_LEFT: result = show_view(walk.previous(m.status.view)); break;
    case GLFW_KEY_UP: result = show_view(walk.row_above(m.status.view)); break;
    case GLFW_KEY_DOWN: result = show_view(walk.row_below(m.status.view)); break;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD: result = set_zoom(m.status.zoom * kZoomStep); break;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT: result = set_zoom(m.status.zoom / kZoomStep); break;
    case GLFW_KEY_0: result = set_zoom(1.0); break;
    case GLFW_KEY_T:
      m.style.tint_tangible = !m.style.tint_tangible;
      m.status.tint = m.style.tint_tangible;
      break;
    case GLFW_KEY_R:
      if (action != GLFW_PRESS) break;
      if (!m.status.recording) {
        (void)m.writer->finish();
        m.status.last_trace = m.next_name("trace", ".csv", m.trace_count);
        m.start_writer(m.status.last_trace);
        m.markers.clear();
        m.next_marker_ns = 0;
        m.status.recording = true;
      } else {
        result = m.writer->finish();
        m.start_writer({});
        m.status.recording = false;
      }
      break;
    case GLFW_KEY_H: m.status.cursor_shown = !m.status.cursor_shown; break;
    case GLFW_KEY_P:
    case GLFW_KEY_F12:
      if (action == GLFW_PRESS) result = save_screenshot(m.next_name("screenshot", ".png", m.screenshot_count));
      break;
    case GLFW_KEY_PAGE_UP:
      if (m.mouse) m.mouse->move_depth_mm(-kWheelDepthMm);
      break;
    case GLFW_KEY_PAGE_DOWN:
      if (m.mouse) m.mouse->move_depth_mm(kWheelDepthMm);
      break;
    case GLFW_KEY_ESCAPE:
    case GLFW_KEY_Q: m.close_requested = true; break;
    default: break;
  }
  if (!result) std::fprintf(stderr, "tangible: %s\n", result.error().message().c_str());
}

void Viewer::on_scroll(double dy, bool ctrl) {
  Impl& m = *impl_;
  if (ctrl) {
    Status s = set_zoom(m.status.zoom * std::pow(kZoomStep, dy));
    if (!s) std::fprintf(stderr, "tangible: %s\n", s.error().message().c_str());
  } else if (m.mouse) {
    m.mouse->move_depth_mm(static_cast<float>(-dy) * kWheelDepthMm);  // wheel away: into the scene
  }
}

void Viewer::on_pointer(double window_x, double window_y) {
  Impl& m = *impl_;
  m.pointer_x = window_x;
  m.pointer_y = window_y;
  if (m.mouse == nullptr) return;
  int ww = 0, wh = 0, fw = 0, fh = 0;
  glfwGetWindowSize(m.window, &ww, &wh);
  glfwGetFramebufferSize(m.window, &fw, &fh);
  if (ww <= 0 || wh <= 0) return;
  const Eigen::Vector2d frame(window_x * fw / ww, window_y * fh / wh);
  const Intrinsics& k = m.state.setup->camera.intrinsics();
  const Eigen::Vector2d photo = m.photo_view->layout().photo_from_frame(frame, k.width, k.height);
  // The device point at the handle's current depth whose projection is the pointer: the map
  // sends device z to camera z alone, so solve on that depth plane.
  const Vec3f now = m.mouse->position_mm();
  const Vec3d on_axis = m.state.workspace.camera_from_device(Vec3d(0, 0, now.z()));
  if (!(on_axis.z() > 0)) return;
  const Vec3d target = m.state.setup->camera.camera_from_ideal_pixel(photo, on_axis.z());
  const Vec3d device_mm = m.state.workspace.device_from_camera(target);
  m.mouse->set_pointer_mm(static_cast<float>(device_mm.x()), static_cast<float>(device_mm.y()));
}

Status Viewer::show_view(std::uint32_t view_index) {
  if (view_index == impl_->status.view) return {};
  return impl_->select(view_index, 1.0, std::nullopt);
}

Status Viewer::set_zoom(double zoom) {
  Impl& m = *impl_;
  const double z = std::clamp(zoom, 1.0, kMaxZoom);
  if (z == m.status.zoom) return {};
  return m.select(m.status.view, z, m.proxy_pixel());
}

Status Viewer::save_screenshot(const std::string& path) {
  Impl& m = *impl_;
  if (Status s = write_png(path, m.photo_view->target().read_color(3)); !s) return s;
  m.status.last_screenshot = path;
  return {};
}

const ViewerStatus& Viewer::status() const { return impl_->status; }
const ViewState& Viewer::view_state() const { return impl_->state; }
ServoSnapshot Viewer::servo_state() const { return impl_->loop->state().read(); }
LiveTiming Viewer::live_timing() const { return impl_->loop->live_timing(); }
std::optional<Eigen::Vector2d> Viewer::frame_pixel_of(const Vec3d& world) const {
  return impl_->photo_view->frame_pixel_of(world);
}
std::optional<double> Viewer::mesh_depth_at(const Eigen::Vector2d& frame_pixel) const {
  return impl_->photo_view->mesh_depth_at(frame_pixel);
}
void Viewer::set_cursor_shown(bool shown) { impl_->status.cursor_shown = shown; }
const SceneSession& Viewer::session() const { return impl_->session; }
Device& Viewer::device() { return *impl_->device; }
std::pair<std::uint32_t, std::uint32_t> Viewer::frame_size() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(impl_->window, &w, &h);
  return {static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h)};
}

}  // namespace tangible

// `tangible render SCENE --view N [--proxy x,y,z | --trace TRACE.csv [--sequence N]] [--zoom Z]
// [--size WxH] --out FRAME.png`: the viewer's composition (photo, occluded cursor, force line,
// trace overlay) drawn offscreen through EGL, for tests, documentation and machines without a
// display; with --sequence, N frames of the trace growing over time from one depth pass.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <span>

#include <fmt/format.h>

#include "cli_common.h"
#include "scene_info.h"
#include "tangible/io/csv.h"
#include "tangible/io/image.h"
#include "tangible/io/text_scan.h"
#include "tangible/render/gl_context.h"
#include "tangible/render/photo_view.h"
#include "tangible/render/scene_frame.h"
#include "tangible/scene/scene.h"
#include "tangible/scene/scene_session.h"
#include "tangible/scene/upright.h"
#include "tangible/scene/view_relief.h"
#include "verbs.h"

namespace tangible::cli {
namespace {

// "x,y,z": three finite numbers.
Expected<Vec3d> parse_point(const std::string& option, const std::string& text) {
  Vec3d p;
  std::size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = i < 2 ? text.find(',', start) : text.size();
    if (comma == std::string::npos ||
        !io_detail::parse_number(std::string_view(text).substr(start, comma - start), p[i]) || !std::isfinite(p[i])) {
      return make_error(option + " " + text + ": expected x,y,z (three finite numbers)");
    }
    start = comma + 1;
  }
  if (start != text.size() + 1) return make_error(option + " " + text + ": expected x,y,z (three finite numbers)");
  return p;
}

inline constexpr std::int64_t kMaxSequenceFrames = 100'000;

// The files of a sequence: `out` is a printf pattern with one %d (flags 0 and a width allowed,
// %% for a literal %), or else a folder that gets frame-0000.png, frame-0001.png, ...
Expected<std::vector<std::string>> sequence_paths(const std::string& out, std::uint32_t count) {
  std::vector<std::string> paths;
  paths.reserve(count);
  if (out.find('%') == std::string::npos) {
    int digits = 4;
    for (std::uint32_t n = count - 1; n >= 10'000; n /= 10) ++digits;
    for (std::uint32_t i = 0; i < count; ++i)
      paths.push_back((std::filesystem::path(out) / fmt::format("frame-{:0{}d}.png", i, digits)).string());
    return paths;
  }
  const Error bad =
      make_error("--out " + out + ": expected a folder, or a pattern with one %d such as frames/f-%04d.png");
  std::string prefix, suffix;
  bool zero_pad = false, seen = false;
  int width = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    std::string& part = seen ? suffix : prefix;
    if (out[i] != '%') {
      part += out[i];
      continue;
    }
    if (i + 1 < out.size() && out[i + 1] == '%') {
      part += '%';
      ++i;
      continue;
    }
    if (seen) return bad;
    std::size_t j = i + 1;
    if (j < out.size() && out[j] == '0') {
      zero_pad = true;
      ++j;
    }
    for (; j < out.size() && out[j] >= '0' && out[j] <= '9' && width < 100; ++j) width = width * 10 + (out[j] - '0');
    if (j >= out.size() || out[j] != 'd' || width > 32) return bad;
    seen = true;
    i = j;
  }
  if (!seen) return bad;
  for (std::uint32_t i = 0; i < count; ++i)
    paths.push_back(prefix + (zero_pad ? fmt::format("{:0{}d}", i, width) : fmt::format("{:{}d}", i, width)) + suffix);
  return paths;
}

// Frame k of a sequence shows the rows with t_ms <= t_k, t_k evenly spaced from the first row's
// time to the last's (the last frame is the whole trace). Rows are in time order.
std::vector<std::size_t> sequence_row_counts(std::span<const TraceRow> rows, std::uint32_t frames,
                                             std::vector<double>& t_ms) {
  const double t0 = rows.front().t_ms, t1 = rows.back().t_ms;
  std::vector<std::size_t> counts(frames);
  t_ms.resize(frames);
  for (std::uint32_t k = 0; k < frames; ++k) {
    t_ms[k] = k + 1 == frames ? t1 : t0 + (t1 - t0) * static_cast<double>(k) / static_cast<double>(frames - 1);
    const auto end =
        std::upper_bound(rows.begin(), rows.end(), t_ms[k], [](double t, const TraceRow& row) { return t < row.t_ms; });
    counts[k] = static_cast<std::size_t>(end - rows.begin());
  }
  return counts;
}

// What the options ask for, checked before the scene is opened so that bad options fail fast.
struct RenderRequest {
  std::vector<std::string> sequence_files;  // --sequence: the file of each frame, else empty
  std::optional<Vec3d> proxy;
  std::vector<TraceRow> trace;
  std::optional<std::pair<std::uint32_t, std::uint32_t>> size;

  bool sequence() const { return !sequence_files.empty(); }
};

// --sequence N: the N files it writes (none without --sequence).
Expected<std::vector<std::string>> sequence_files_of(const RenderArgs& args) {
  if (!args.sequence) return std::vector<std::string>{};
  if (*args.sequence < 1 || *args.sequence > kMaxSequenceFrames)
    return make_error(fmt::format("--sequence {}: expected 1 to {} frames", *args.sequence, kMaxSequenceFrames));
  return sequence_paths(args.out, static_cast<std::uint32_t>(*args.sequence));
}

// --trace: its rows, at least one, and in time order where a sequence is drawn from them.
Expected<std::vector<TraceRow>> read_render_trace(const std::string& path, bool sequence) {
  Expected<std::vector<TraceRow>> rows = read_trace_csv(path);
  if (!rows) return rows.error();
  if (rows->empty()) return Error{path, {}, "the trace has no rows"};
  const auto earlier = [](const TraceRow& a, const TraceRow& b) { return a.t_ms < b.t_ms; };
  if (sequence && !std::is_sorted(rows->begin(), rows->end(), earlier))
    return Error{path, {}, "the rows are not in time order (t_ms), so no sequence can be drawn"};
  return rows;
}

// The options in the order they are checked: --sequence and --out, --proxy, --trace, --size.
Expected<RenderRequest> check_render_options(const RenderArgs& args) {
  RenderRequest request;
  Expected<std::vector<std::string>> files = sequence_files_of(args);
  if (!files) return files.error();
  request.sequence_files = std::move(*files);
  if (!args.relief_depth.empty()) {
    if (args.relief && *args.relief == "off")
      return make_error("--relief-depth needs a relief: drop --relief off, or give depth or fill");
    if (Status writable = check_output_path(args.relief_depth, "--relief-depth"); !writable) return writable.error();
  }
  if (!args.proxy.empty()) {
    Expected<Vec3d> p = parse_point("--proxy", args.proxy);
    if (!p) return p.error();
    request.proxy = *p;
  }
  if (!args.trace.empty()) {
    Expected<std::vector<TraceRow>> rows = read_render_trace(args.trace, request.sequence());
    if (!rows) return rows.error();
    request.trace = std::move(*rows);
  }
  if (!args.size.empty()) {
    auto s = parse_frame_size(args.size, 1);
    if (!s) return s.error();
    request.size = *s;
  }
  return request;
}

// The scene, the view to draw (--view, or the walkthrough's first) and that view's photo.
struct RenderScene {
  SceneSession session;
  std::uint32_t view = kInvalidId;
  Image photo;
};

Expected<RenderScene> open_render_scene(const RenderArgs& args) {
  SceneSessionOptions options;
  options.model_path = args.haptics_model;
  options.scene.image_dir = args.images;
  options.scene.upright = !args.no_upright;
  DeviceFlags flags;
  flags.workspace = args.workspace;
  Expected<DeviceBox> box = device_box_of(flags);
  if (!box) return box.error();
  options.box = *box;
  Expected<SceneSession> session = SceneSession::open(args.scene, options);
  if (!session) return session.error();
  std::uint32_t view = session->first_view();
  if (!args.view.empty()) {
    view = find_view(session->scene(), args.view);
    if (view == kInvalidId) return Error{args.scene, {}, "no view with id or name " + args.view};
  }
  const View& v = session->scene().views[view];
  if (v.image_path.empty()) return Error{args.scene, {}, "view " + args.view + " has no photo to draw"};
  Expected<Image> photo = read_view_photo(v);
  if (!photo) return photo.error();
  return RenderScene{std::move(*session), view, std::move(*photo)};
}

// Where the cursor is drawn: at --proxy, or at the trace's last sample with its force; nowhere
// without either.
struct CursorPlacement {
  Vec3f world = Vec3f::Zero();
  Vec3f force = Vec3f::Zero();
  bool contact = false;
  bool shown = false;
};

CursorPlacement place_cursor(const RenderRequest& request) {
  CursorPlacement c;
  if (request.proxy) {
    c.world = request.proxy->cast<float>();
    c.shown = true;
  } else if (!request.trace.empty()) {
    const TraceRow& last = request.trace.back();
    c.world = {last.proxy[0], last.proxy[1], last.proxy[2]};
    c.force = {last.force[0], last.force[1], last.force[2]};
    c.contact = last.contact;
    c.shown = true;
  }
  return c;
}

// The zoom centre: the cursor's pixel when there is a cursor in front of the camera.
std::optional<Eigen::Vector2d> zoom_pixel_of(const View& view, const CursorPlacement& cursor) {
  if (!cursor.shown) return std::nullopt;
  const ViewCamera camera = ViewCamera::of_photo(view);
  const Vec3d c = camera.camera_from_world(cursor.world.cast<double>());
  if (c.z() <= 0) return std::nullopt;
  return camera.ideal_pixel_from_camera(c);
}

// The photo view with the mesh, the view's photo and depth, and the zoom set (a GL context
// must be current).
Expected<PhotoView> make_photo_view(const HapticMesh& mesh, const Image& photo, const ViewSetup& setup, double zoom,
                                    const std::optional<Eigen::Vector2d>& zoom_pixel) {
  Expected<PhotoView> photo_view = PhotoView::create();
  if (!photo_view) return photo_view.error();
  if (Status s = photo_view->set_mesh(mesh.arrays().positions, mesh.arrays().faces); !s) return s.error();
  if (Status s = photo_view->set_view(photo, setup.camera, setup.depth, setup.faces); !s) return s.error();
  const Intrinsics& k = setup.camera.intrinsics();
  photo_view->set_zoom(zoom, zoom_pixel.value_or(Eigen::Vector2d(k.width / 2.0, k.height / 2.0)));
  return photo_view;
}

double milliseconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// What every frame shares: its size and style, and the workspace that sizes the cursor.
struct FramePlan {
  std::uint32_t width = 0, height = 0;
  FrameStyle style;
  const WorkspaceMap* workspace = nullptr;
  double cursor_depth = 0;  // the cursor's depth in the view's camera frame
  double cursor_radius_mm = kCursorRadiusMm;
};

// Where the cursor ended up in the frame, told apart so that no case passes silently.
std::string cursor_state(const PhotoView& view, const FramePlan& plan, float radius,
                         const std::optional<Eigen::Vector2d>& pixel) {
  if (!(plan.cursor_depth > 0) || !pixel) return "behind-camera";
  if (!(pixel->x() >= 0 && pixel->y() >= 0 && pixel->x() < plan.width && pixel->y() < plan.height)) return "off-screen";
  const std::optional<double> mesh = view.mesh_depth_at(*pixel);
  return mesh && *mesh < plan.cursor_depth - radius ? "occluded" : "visible";
}

// One frame: the cursor and the whole trace, written to --out.
Status draw_single_frame(PhotoView& photo_view, const FramePlan& plan, const RenderRequest& request,
                         const CursorPlacement& placement, const std::string& out, RenderSummary& summary) {
  CursorDraw cursor =
      cursor_in_workspace(*plan.workspace, placement.world, placement.force, placement.contact, plan.cursor_radius_mm);
  cursor.visible = placement.shown;
  const std::vector<TraceMarker> markers = trace_markers(request.trace);
  const auto start = std::chrono::steady_clock::now();
  if (Status s = photo_view.compose(plan.width, plan.height, cursor, markers, plan.style); !s) return s;
  const Image frame = photo_view.target().read_color(3);
  summary.frame_ms = milliseconds_since(start);
  if (Status s = write_png(out, frame); !s) return s;
  summary.trace_markers = markers.size();
  if (placement.shown) {
    const std::optional<Eigen::Vector2d> pixel = photo_view.frame_pixel_of(placement.world.cast<double>());
    summary.cursor = RenderedCursor{placement.world, cursor.radius_world, placement.contact, pixel,
                                    cursor_state(photo_view, plan, cursor.radius_world, pixel)};
  }
  return {};
}

// The folder the frames go in: --out itself, or the pattern's folder (made where missing).
Status make_sequence_folder(const std::string& out, const std::string& first_file) {
  std::error_code ec;
  const std::filesystem::path folder =
      out.find('%') == std::string::npos ? std::filesystem::path(out) : std::filesystem::path(first_file).parent_path();
  if (!folder.empty()) std::filesystem::create_directories(folder, ec);
  if (ec) return Error{folder.string(), {}, "cannot create the folder: " + ec.message()};
  return {};
}

// The frames of --sequence, the trace growing over time. The zoom centre stays the whole
// trace's end, so the depth pass runs once for all frames and the last frame is the plain
// render of the whole trace.
Status draw_sequence(PhotoView& photo_view, const FramePlan& plan, const RenderRequest& request, const std::string& out,
                     RenderSummary& summary) {
  const std::vector<std::string>& files = request.sequence_files;
  std::vector<double> frame_t_ms;
  const std::vector<std::size_t> counts =
      sequence_row_counts(request.trace, static_cast<std::uint32_t>(files.size()), frame_t_ms);
  if (Status s = make_sequence_folder(out, files.front()); !s) return s;
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t f = 0; f < files.size(); ++f) {
    const std::span<const TraceRow> rows(request.trace.data(), counts[f]);
    const TraceRow& last = rows.back();
    const CursorDraw cursor =
        cursor_in_workspace(*plan.workspace, {last.proxy[0], last.proxy[1], last.proxy[2]},
                            {last.force[0], last.force[1], last.force[2]}, last.contact, plan.cursor_radius_mm);
    if (Status s = photo_view.compose(plan.width, plan.height, cursor, trace_markers(rows), plan.style); !s) return s;
    if (Status s = write_png(files[f], photo_view.target().read_color(3)); !s) return s;
  }
  summary.frames_ms = milliseconds_since(start);
  for (std::size_t f = 0; f < files.size(); ++f)
    summary.frames.push_back({files[f], frame_t_ms[f], counts[f], request.trace[counts[f] - 1].contact});
  summary.trace_rows = request.trace.size();
  summary.depth_passes = photo_view.depth_passes();
  return {};
}

nlohmann::json view_json(const RenderSummary& s) {
  return {{"index", s.view_index}, {"id", s.view_id}, {"name", s.view_name}};
}

void print_sequence(const RenderSummary& s, bool json) {
  if (!json) {
    std::cerr << fmt::format("tangible: wrote {} frames {} ... {} ({} x {}, view {} \"{}\", {} faces in view)\n",
                             s.frames.size(), s.frames.front().file, s.frames.back().file, s.width, s.height, s.view_id,
                             s.view_name, s.view_faces);
    return;
  }
  nlohmann::json files = nlohmann::json::array(), frames = nlohmann::json::array();
  for (const SequenceFrame& f : s.frames) {
    files.push_back(f.file);
    frames.push_back({{"file", f.file}, {"t_ms", f.t_ms}, {"rows", f.rows}, {"contact", f.contact}});
  }
  print_json({{"out", s.out},
              {"files", files},
              {"frames", frames},
              {"width", s.width},
              {"height", s.height},
              {"view", view_json(s)},
              {"view_faces", s.view_faces},
              {"trace_rows", s.trace_rows},
              {"depth_passes", s.depth_passes},
              {"depth_pass_ms", s.depth_pass_ms},
              {"frames_ms", s.frames_ms},
              {"renderer", s.renderer}});
}

void print_single_frame(const RenderSummary& s, bool json) {
  if (!json) {
    std::cerr << fmt::format("tangible: wrote {} ({} x {}, view {} \"{}\", {} faces in view)\n", s.out, s.width,
                             s.height, s.view_id, s.view_name, s.view_faces);
    if (s.cursor && s.cursor->state != "visible") std::cerr << "  the cursor is " << s.cursor->state << "\n";
    return;
  }
  nlohmann::json j = {{"out", s.out},
                      {"width", s.width},
                      {"height", s.height},
                      {"view", view_json(s)},
                      {"view_faces", s.view_faces},
                      {"relief", s.relief},
                      {"depth_pass_ms", s.depth_pass_ms},
                      {"frame_ms", s.frame_ms},
                      {"trace_markers", s.trace_markers},
                      {"renderer", s.renderer}};
  if (s.cursor) {
    const RenderedCursor& c = *s.cursor;
    j["cursor"] = {
        {"world", {c.world.x(), c.world.y(), c.world.z()}}, {"radius_world", c.radius_world}, {"contact", c.contact}};
    if (c.frame_pixel) j["cursor"]["frame_pixel"] = {c.frame_pixel->x(), c.frame_pixel->y()};
    j["cursor"]["state"] = c.state;
  }
  if (s.relief != "off") {
    j["relief_faces"] = s.relief_faces;
    j["tangible_fraction"] = {{"mesh", s.mesh_fraction}, {"with_relief", s.relief_fraction}};
    if (!s.relief_depth.empty()) j["relief_depth"] = s.relief_depth;
  }
  print_json(j);
}

// What was drawn: a line on stderr, or one JSON object on stdout with --json.
void print_render(const RenderSummary& summary, bool json) {
  if (summary.is_sequence()) {
    print_sequence(summary, json);
  } else {
    print_single_frame(summary, json);
  }
}

}  // namespace

// Checks the options, opens the scene and its view, then draws one frame or the sequence.
Expected<RenderSummary> run_render(const RenderArgs& args) {
  Expected<RenderRequest> request = check_render_options(args);
  if (!request) return request.error();
  Expected<RenderScene> scene = open_render_scene(args);
  if (!scene) return scene.error();
  const View& v = scene->session.scene().views[scene->view];
  const CursorPlacement cursor = place_cursor(*request);
  const std::optional<Eigen::Vector2d> zoom_pixel = zoom_pixel_of(v, cursor);
  Expected<ViewState> state = scene->session.select_view(scene->view, args.zoom, zoom_pixel);
  if (!state) return state.error();
  Expected<OffscreenContext> context = OffscreenContext::create();
  if (!context) return context.error();
  const ViewSetup& setup = *state->setup;
  Expected<PhotoView> photo_view =
      make_photo_view(scene->session.model()->mesh, scene->photo, setup, args.zoom, zoom_pixel);
  if (!photo_view) return photo_view.error();
  // The relief as --haptics view touches it: in the depth pass, and tinted apart from the mesh.
  const ReliefMode relief_mode =
      parse_relief_mode(args.relief.value_or(args.relief_depth.empty() ? "off" : "fill")).value_or(ReliefMode::kOff);
  std::optional<Relief> relief;
  std::size_t relief_faces = 0;
  if (relief_mode != ReliefMode::kOff) {
    const HapticMesh::Arrays& a = scene->session.model()->mesh.arrays();
    Expected<Relief> built =
        build_view_relief(v, scene->session.scene().format, setup, a.positions, a.faces, relief_mode);
    if (!built) return built.error();
    relief = std::move(*built);
    const TriangleMesh surface = relief_mesh(*relief);
    relief_faces = surface.face_count();
    if (Status s = photo_view->set_relief(surface.positions, surface.faces); !s) return s.error();
    if (!args.relief_depth.empty()) {
      if (Status s = write_png(args.relief_depth, relief_depth_image(*relief)); !s) return s.error();
    }
  }

  const Intrinsics& k = setup.camera.intrinsics();
  FramePlan plan;
  plan.width = request->size ? request->size->first : k.width;
  plan.height = request->size ? request->size->second : k.height;
  plan.style.tint_tangible = args.tint;
  plan.workspace = &state->workspace;
  plan.cursor_depth = ViewCamera::of_photo(v).camera_from_world(cursor.world.cast<double>()).z();
  plan.cursor_radius_mm = args.cursor_radius_mm;
  RenderSummary summary;
  summary.out = args.out;
  summary.width = plan.width;
  summary.height = plan.height;
  summary.view_index = scene->view;
  summary.view_id = v.id;
  summary.view_name = v.name;
  summary.view_faces = setup.faces.size();
  summary.relief = to_string(relief_mode);
  if (relief) {
    summary.relief_faces = relief_faces;
    summary.mesh_fraction = mesh_tangible_fraction(*relief);
    summary.relief_fraction = relief_tangible_fraction(*relief);
    summary.relief_depth = args.relief_depth;
  }
  summary.renderer = context->description();
  const Status drawn = request->sequence() ? draw_sequence(*photo_view, plan, *request, args.out, summary)
                                           : draw_single_frame(*photo_view, plan, *request, cursor, args.out, summary);
  if (!drawn) return drawn.error();
  summary.depth_pass_ms = photo_view->last_depth_pass_ms();
  return summary;
}

void register_render(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* verb =
      app.add_subcommand("render", "Render a view's frame offscreen (photo, occluded cursor, trace) to PNG");
  verb->footer("Example: tangible render sample --view 0 --trace trace.csv --out frame.png --json");
  verb->add_option("SCENE", args->scene, "MVE scene folder or COLMAP model folder")->required();
  verb->add_option("--view", args->view, "View id or photo name (default: the first of the walkthrough)");
  verb->add_option("--proxy", args->proxy, "The cursor at this world point x,y,z");
  verb->add_option("--trace", args->trace,
                   "Draw this TRACE.csv: samples at 20 Hz with force lines, the cursor at its end");
  verb->add_option("--sequence", args->sequence,
                   "Write N frames of the trace growing over time (--out is then a folder, or a pattern with %d)");
  verb->add_option("--zoom", args->zoom, "Zoom about the cursor (or the photo centre)")->check(CLI::Range(1.0, 64.0));
  verb->add_option("--size", args->size, "Frame size WxH (default: the photo's own), the photo letterboxed");
  verb->add_option("--mesh", args->haptics_model, "Mesh or .tgc cache to use instead of the scene's mesh");
  verb->add_option("--images", args->images,
                   "COLMAP: the folder of the photos (default: images/ in or above the model)");
  verb->add_option("--workspace", args->workspace,
                   "The device's usable box WxHxD in mm, which sizes the cursor (default: the Touch's 160x120x70)");
  verb->add_option("--cursor-radius", args->cursor_radius_mm, "The cursor ball's radius in device mm")
      ->check(CLI::Range(0.1, 50.0));
  verb->add_flag("--tint", args->tint,
                 "Tint the tangible region: where the mesh has depth (blue) and where the relief does (orange)");
  verb->add_option("--relief", args->relief,
                   "Draw the relief --haptics view touches behind the mesh (hides the cursor, tinted apart): from the "
                   "view's depth map and a fill (fill), the depth map alone (depth), or none (off, the default)")
      ->check(CLI::IsMember({"off", "depth", "fill"}));
  verb->add_option("--relief-depth", args->relief_depth,
                   "Write the relief's depth as a grey PNG (near bright, far dark, black where none; --relief "
                   "defaults to fill)");
  verb->add_option("--out", args->out, "Write the frame here (PNG); with --sequence a folder or f-%04d.png")
      ->required();
  add_no_upright_flag(*verb, args->no_upright);
  verb->add_flag("--json", args->json, "Print what was drawn as one JSON object on stdout");
  verb->get_option("--proxy")->excludes(verb->get_option("--trace"));
  verb->get_option("--sequence")->needs(verb->get_option("--trace"));
  verb->callback([args, &exit_code] {
    exit_code = report(run_render(*args), [&args](const RenderSummary& s) { print_render(s, args->json); });
  });
}

}  // namespace tangible::cli

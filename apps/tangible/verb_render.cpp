// `tangible render SCENE --view N [--proxy x,y,z | --trace TRACE.csv [--sequence N]] [--zoom Z]
// [--size WxH] --out FRAME.png`: the viewer's composition (photo, occluded cursor, force line,
// trace overlay) drawn offscreen through EGL, for tests, documentation and machines without a
// display; with --sequence, N frames of the trace growing over time from one depth pass.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <span>

#include <fmt/format.h>

#include "cli_common.h"
#include "tangible/io/csv.h"
#include "tangible/io/image.h"
#include "tangible/io/text_scan.h"
#include "tangible/render/gl_context.h"
#include "tangible/render/photo_view.h"
#include "tangible/render/scene_frame.h"
#include "tangible/scene/scene.h"
#include "tangible/scene/scene_session.h"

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
  const Error bad = make_error("--out " + out + ": expected a folder, or a pattern with one %d such as frames/f-%04d.png");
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
    const auto end = std::upper_bound(rows.begin(), rows.end(), t_ms[k],
                                      [](double t, const TraceRow& row) { return t < row.t_ms; });
    counts[k] = static_cast<std::size_t>(end - rows.begin());
  }
  return counts;
}

}  // namespace

void register_render(CLI::App& app, int& exit_code) {
  struct Args {
    std::string scene, view, proxy, trace, size, out, haptics_model;
    double zoom = 1;
    std::int64_t sequence = 0;
    bool tint = false, json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* verb = app.add_subcommand("render", "Render a view's frame offscreen (photo, occluded cursor, trace) to PNG");
  verb->add_option("SCENE", args->scene, "MVE scene folder or COLMAP model folder")->required();
  verb->add_option("--view", args->view, "View id or photo name (default: the first of the walkthrough)");
  verb->add_option("--proxy", args->proxy, "The cursor at this world point x,y,z");
  verb->add_option("--trace", args->trace, "Draw this TRACE.csv: samples at 20 Hz with force lines, the cursor at its end");
  verb->add_option("--sequence", args->sequence,
                   "Write N frames of the trace growing over time (--out is then a folder, or a pattern with %d)");
  verb->add_option("--zoom", args->zoom, "Zoom about the cursor (or the photo centre)")->check(CLI::Range(1.0, 64.0));
  verb->add_option("--size", args->size, "Frame size WxH (default: the photo's own), the photo letterboxed");
  verb->add_option("--model", args->haptics_model, "Mesh or .tgc cache to use instead of the scene's mesh");
  verb->add_flag("--tint", args->tint, "Tint the tangible region (where the mesh has depth)");
  verb->add_option("--out", args->out, "Write the frame here (PNG); with --sequence a folder or f-%04d.png")
      ->required();
  verb->add_flag("--json", args->json, "Print what was drawn as one JSON object on stdout");
  verb->get_option("--proxy")->excludes(verb->get_option("--trace"));
  verb->get_option("--sequence")->needs(verb->get_option("--trace"));
  verb->callback([args, verb, &exit_code] {
    const bool sequence = verb->count("--sequence") > 0;
    std::vector<std::string> sequence_files;
    if (sequence) {
      if (args->sequence < 1 || args->sequence > kMaxSequenceFrames) {
        exit_code = fail(make_error(fmt::format("--sequence {}: expected 1 to {} frames", args->sequence, kMaxSequenceFrames)));
        return;
      }
      Expected<std::vector<std::string>> paths = sequence_paths(args->out, static_cast<std::uint32_t>(args->sequence));
      if (!paths) {
        exit_code = fail(paths.error());
        return;
      }
      sequence_files = std::move(*paths);
    }
    std::optional<Vec3d> proxy;
    if (!args->proxy.empty()) {
      Expected<Vec3d> p = parse_point("--proxy", args->proxy);
      if (!p) {
        exit_code = fail(p.error());
        return;
      }
      proxy = *p;
    }
    std::vector<TraceRow> trace;
    if (!args->trace.empty()) {
      Expected<std::vector<TraceRow>> rows = read_trace_csv(args->trace);
      if (!rows) {
        exit_code = fail(rows.error());
        return;
      }
      if (rows->empty()) {
        exit_code = fail(Error{args->trace, {}, "the trace has no rows"});
        return;
      }
      trace = std::move(*rows);
      if (sequence && !std::is_sorted(trace.begin(), trace.end(),
                                      [](const TraceRow& a, const TraceRow& b) { return a.t_ms < b.t_ms; })) {
        exit_code = fail(Error{args->trace, {}, "the rows are not in time order (t_ms), so no sequence can be drawn"});
        return;
      }
    }
    std::optional<std::pair<std::uint32_t, std::uint32_t>> size;
    if (!args->size.empty()) {
      auto s = parse_frame_size(args->size, 1);
      if (!s) {
        exit_code = fail(s.error());
        return;
      }
      size = *s;
    }
    SceneSessionOptions options;
    options.model_path = args->haptics_model;
    Expected<SceneSession> session = SceneSession::open(args->scene, options);
    if (!session) {
      exit_code = fail(session.error());
      return;
    }
    std::uint32_t view = session->first_view();
    if (!args->view.empty()) {
      view = find_view(session->scene(), args->view);
      if (view == kInvalidId) {
        exit_code = fail(Error{args->scene, {}, "no view with id or name " + args->view});
        return;
      }
    }
    const View& v = session->scene().views[view];
    if (v.image_path.empty()) {
      exit_code = fail(Error{args->scene, {}, "view " + args->view + " has no photo to draw"});
      return;
    }
    Expected<Image> photo = read_image(v.image_path);
    if (!photo) {
      exit_code = fail(photo.error());
      return;
    }
    // The cursor: the proxy, or the trace's last sample.
    Vec3f cursor_world = Vec3f::Zero(), force = Vec3f::Zero();
    bool contact = false, has_cursor = false;
    if (proxy) {
      cursor_world = proxy->cast<float>();
      has_cursor = true;
    } else if (!trace.empty()) {
      const TraceRow& last = trace.back();
      cursor_world = {last.proxy[0], last.proxy[1], last.proxy[2]};
      force = {last.force[0], last.force[1], last.force[2]};
      contact = last.contact;
      has_cursor = true;
    }
    // Zoom about the cursor's pixel when there is one in front of the camera.
    std::optional<Eigen::Vector2d> zoom_pixel;
    if (has_cursor) {
      const ViewCamera camera = ViewCamera::of_photo(v);
      const Vec3d c = camera.camera_from_world(cursor_world.cast<double>());
      if (c.z() > 0) zoom_pixel = camera.ideal_pixel_from_camera(c);
    }
    Expected<ViewState> state = session->select_view(view, args->zoom, zoom_pixel);
    if (!state) {
      exit_code = fail(state.error());
      return;
    }

    Expected<OffscreenContext> context = OffscreenContext::create();
    if (!context) {
      exit_code = fail(context.error());
      return;
    }
    Expected<PhotoView> photo_view = PhotoView::create();
    if (!photo_view) {
      exit_code = fail(photo_view.error());
      return;
    }
    const HapticMesh& mesh = session->model()->mesh;
    if (Status s = photo_view->set_mesh(mesh.arrays().positions, mesh.arrays().faces); !s) {
      exit_code = fail(s.error());
      return;
    }
    const ViewSetup& setup = *state->setup;
    if (Status s = photo_view->set_view(*photo, setup.camera, setup.depth, setup.faces); !s) {
      exit_code = fail(s.error());
      return;
    }
    const Intrinsics& k = setup.camera.intrinsics();
    photo_view->set_zoom(args->zoom, zoom_pixel.value_or(Eigen::Vector2d(k.width / 2.0, k.height / 2.0)));
    CursorDraw cursor = cursor_in_workspace(state->workspace, cursor_world, force, contact);
    cursor.visible = has_cursor;
    const std::vector<TraceMarker> markers = trace_markers(trace);
    FrameStyle style;
    style.tint_tangible = args->tint;
    const std::uint32_t width = size ? size->first : k.width, height = size ? size->second : k.height;
    if (sequence) {
      // The zoom centre stays the whole trace's end, so the depth pass runs once for all frames
      // and the last frame is the plain render of the whole trace.
      std::vector<double> frame_t_ms;
      const std::vector<std::size_t> counts = sequence_row_counts(trace, static_cast<std::uint32_t>(sequence_files.size()),
                                                                  frame_t_ms);
      std::error_code ec;
      const std::filesystem::path folder = args->out.find('%') == std::string::npos
                                               ? std::filesystem::path(args->out)
                                               : std::filesystem::path(sequence_files.front()).parent_path();
      if (!folder.empty()) std::filesystem::create_directories(folder, ec);
      if (ec) {
        exit_code = fail(Error{folder.string(), {}, "cannot create the folder: " + ec.message()});
        return;
      }
      const auto start = std::chrono::steady_clock::now();
      for (std::size_t f = 0; f < sequence_files.size(); ++f) {
        const std::span<const TraceRow> rows(trace.data(), counts[f]);
        const TraceRow& last = rows.back();
        const CursorDraw frame_cursor =
            cursor_in_workspace(state->workspace, {last.proxy[0], last.proxy[1], last.proxy[2]},
                                {last.force[0], last.force[1], last.force[2]}, last.contact);
        if (Status s = photo_view->compose(width, height, frame_cursor, trace_markers(rows), style); !s) {
          exit_code = fail(s.error());
          return;
        }
        if (Status s = write_png(sequence_files[f], photo_view->target().read_color(3)); !s) {
          exit_code = fail(s.error());
          return;
        }
      }
      const double total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      if (args->json) {
        nlohmann::json frames = nlohmann::json::array();
        for (std::size_t f = 0; f < sequence_files.size(); ++f)
          frames.push_back({{"file", sequence_files[f]}, {"t_ms", frame_t_ms[f]}, {"rows", counts[f]},
                            {"contact", trace[counts[f] - 1].contact}});
        print_json({{"out", args->out},
                    {"files", sequence_files},
                    {"frames", frames},
                    {"width", width},
                    {"height", height},
                    {"view", {{"index", view}, {"id", v.id}, {"name", v.name}}},
                    {"view_faces", setup.faces.size()},
                    {"trace_rows", trace.size()},
                    {"depth_passes", photo_view->depth_passes()},
                    {"depth_pass_ms", photo_view->last_depth_pass_ms()},
                    {"frames_ms", total_ms},
                    {"renderer", context->description()}});
      } else {
        std::cerr << fmt::format("tangible: wrote {} frames {} ... {} ({} x {}, view {} \"{}\", {} faces in view)\n",
                                 sequence_files.size(), sequence_files.front(), sequence_files.back(), width, height,
                                 v.id, v.name, setup.faces.size());
      }
      return;
    }
    const auto start = std::chrono::steady_clock::now();
    if (Status s = photo_view->compose(width, height, cursor, markers, style); !s) {
      exit_code = fail(s.error());
      return;
    }
    const Image frame = photo_view->target().read_color(3);
    const double frame_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (Status s = write_png(args->out, frame); !s) {
      exit_code = fail(s.error());
      return;
    }
    if (args->json) {
      nlohmann::json j = {{"out", args->out},
                          {"width", width},
                          {"height", height},
                          {"view", {{"index", view}, {"id", v.id}, {"name", v.name}}},
                          {"view_faces", setup.faces.size()},
                          {"depth_pass_ms", photo_view->last_depth_pass_ms()},
                          {"frame_ms", frame_ms},
                          {"trace_markers", markers.size()},
                          {"renderer", context->description()}};
      if (has_cursor) {
        const std::optional<Eigen::Vector2d> pixel = photo_view->frame_pixel_of(cursor_world.cast<double>());
        j["cursor"] = {{"world", {cursor_world.x(), cursor_world.y(), cursor_world.z()}},
                       {"radius_world", cursor.radius_world},
                       {"contact", contact}};
        if (pixel) j["cursor"]["frame_pixel"] = {pixel->x(), pixel->y()};
      }
      print_json(j);
    } else {
      std::cerr << fmt::format("tangible: wrote {} ({} x {}, view {} \"{}\", {} faces in view)\n", args->out, width,
                               height, v.id, v.name, setup.faces.size());
    }
  });
}

}  // namespace tangible::cli

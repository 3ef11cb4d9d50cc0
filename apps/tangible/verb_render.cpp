// `tangible render SCENE --view N [--proxy x,y,z | --trace TRACE.csv] [--zoom Z] [--size WxH]
// --out FRAME.png`: the viewer's composition (photo, occluded cursor, force line, trace
// overlay) drawn offscreen through EGL, for tests, documentation and machines without a display.
#include <chrono>
#include <cmath>
#include <iostream>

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

// "WxH", each 1..16384.
Expected<std::pair<std::uint32_t, std::uint32_t>> parse_size(const std::string& text) {
  const std::size_t x = text.find('x');
  double w = 0, h = 0;
  if (x == std::string::npos || !io_detail::parse_number(std::string_view(text).substr(0, x), w) ||
      !io_detail::parse_number(std::string_view(text).substr(x + 1), h) || w < 1 || h < 1 || w > 16384 || h > 16384 ||
      w != std::floor(w) || h != std::floor(h)) {
    return make_error("--size " + text + ": expected WxH, whole numbers from 1 to 16384");
  }
  return std::pair{static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h)};
}

}  // namespace

void register_render(CLI::App& app, int& exit_code) {
  struct Args {
    std::string scene, view, proxy, trace, size, out, haptics_model;
    double zoom = 1;
    bool tint = false, json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* verb = app.add_subcommand("render", "Render a view's frame offscreen (photo, occluded cursor, trace) to PNG");
  verb->add_option("SCENE", args->scene, "MVE scene folder or COLMAP model folder")->required();
  verb->add_option("--view", args->view, "View id or photo name (default: the first of the walkthrough)");
  verb->add_option("--proxy", args->proxy, "The cursor at this world point x,y,z");
  verb->add_option("--trace", args->trace, "Draw this TRACE.csv: samples at 20 Hz with force lines, the cursor at its end");
  verb->add_option("--zoom", args->zoom, "Zoom about the cursor (or the photo centre)")->check(CLI::Range(1.0, 64.0));
  verb->add_option("--size", args->size, "Frame size WxH (default: the photo's own), the photo letterboxed");
  verb->add_option("--model", args->haptics_model, "Mesh or .tgc cache to use instead of the scene's mesh");
  verb->add_flag("--tint", args->tint, "Tint the tangible region (where the mesh has depth)");
  verb->add_option("--out", args->out, "Write the frame here (PNG)")->required();
  verb->add_flag("--json", args->json, "Print what was drawn as one JSON object on stdout");
  verb->get_option("--proxy")->excludes(verb->get_option("--trace"));
  verb->callback([args, &exit_code] {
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
    }
    std::optional<std::pair<std::uint32_t, std::uint32_t>> size;
    if (!args->size.empty()) {
      auto s = parse_size(args->size);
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

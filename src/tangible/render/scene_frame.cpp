#include "tangible/render/scene_frame.h"

namespace tangible {

CursorDraw cursor_in_workspace(const WorkspaceMap& map, const Vec3f& proxy_world, const Vec3f& force_world_N,
                               bool contact, double radius_mm) {
  CursorDraw c;
  c.proxy_world = proxy_world;
  c.force_world_N = force_world_N;
  c.contact = contact;
  c.radius_world = static_cast<float>(radius_mm * map.world_units_per_mm());
  c.line_world_per_N = static_cast<float>(kForceLineMmPerN * map.world_units_per_mm());
  return c;
}

std::vector<TraceMarker> trace_markers(std::span<const TraceRow> rows, double hz) {
  std::vector<TraceMarker> markers;
  const double step_ms = 1000.0 / hz;
  double next_ms = -1e300;
  for (const TraceRow& row : rows) {
    if (row.t_ms < next_ms) continue;
    markers.push_back(
        {Vec3f(row.proxy[0], row.proxy[1], row.proxy[2]), Vec3f(row.force[0], row.force[1], row.force[2])});
    next_ms = row.t_ms + step_ms;
  }
  return markers;
}

}  // namespace tangible

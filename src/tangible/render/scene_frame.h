// What the viewer and `tangible render` draw for a view: the cursor sized in device
// millimetres (so it looks the same in every view and zoom) and trace markers at 20 Hz (Fig. 13).
#pragma once

#include <span>
#include <vector>

#include "tangible/io/csv.h"
#include "tangible/render/photo_view.h"
#include "tangible/scene/workspace.h"

namespace tangible {

inline constexpr double kCursorRadiusMm = 2.5;
inline constexpr double kForceLineMmPerN = 4.0;
inline constexpr double kTraceMarkerHz = 20.0;

CursorDraw cursor_in_workspace(const WorkspaceMap& map, const Vec3f& proxy_world, const Vec3f& force_world_N,
                               bool contact, double radius_mm = kCursorRadiusMm);

// One marker per 1 / hz of trace time (the first row, then each row at least 1 / hz later).
std::vector<TraceMarker> trace_markers(std::span<const TraceRow> rows, double hz = kTraceMarkerHz);

}  // namespace tangible

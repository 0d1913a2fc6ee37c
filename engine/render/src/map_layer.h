#pragma once
// A where-it-works map on the floor of the arena (t = 0), under the obstacles, the funnels and
// the floor's grid lines.

#include <optional>

#include "funnelras/render.h"
#include "pen.h"
#include "scene.h"

namespace funnelras::render::internal {

/// The colour a map cell of `status` is drawn in over the floor, or nothing (left as floor).
std::optional<Color> MapCellColor(RunStatus status);

/// @pre CheckOptions accepted the map for `frame`'s components.
void DrawMap(const MapLayer& map, const Frame& frame, const Pen& pen, SceneGeometry* geometry);

}  // namespace funnelras::render::internal

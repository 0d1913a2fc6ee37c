#pragma once
// The three axes: x_i and x_j along the floor's edges nearest the eye, t upright at the
// floor's leftmost corner on screen; each with ticks, tick labels and its name.

#include <string>
#include <vector>

#include "pen.h"
#include "scene.h"

namespace funnelras::render::internal {

/// `names` are the constrained components' names, by constrained component, in Math()'s
/// notation ("x_{1}").
void DrawAxes(const Frame& frame, const std::vector<std::string>& names, const Pen& pen,
              SceneGeometry* geometry);

}  // namespace funnelras::render::internal

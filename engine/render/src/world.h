#pragma once
// The world's geometry: the floor of X with its grid and wire frame, the obstacles and the
// target as prisms over t ∈ [0, t_top], and each run's funnel tube and path.

#include <cstddef>

#include "funnelras/render.h"
#include "pen.h"
#include "scene.h"

namespace funnelras::render::internal {

/// The floor, the obstacles and the target.
void DrawArena(const Scenario& scenario, const Frame& frame, const Pen& pen,
               SceneGeometry* geometry);

/// Run `k`'s funnel tube, then its path, drawn from state components `xi` and `xj` (those of
/// the frame's constrained components).
void DrawRun(const RunResult& run, std::size_t k, int xi, int xj, const Frame& frame,
             const Pen& pen, SceneGeometry* geometry);

}  // namespace funnelras::render::internal

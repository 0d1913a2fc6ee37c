#pragma once
// The legend column on the image's right: the scenario's name, a line per drawn run with its
// status, and swatches for the funnel, the target and the obstacles.

#include <cstddef>
#include <vector>

#include "funnelras/render.h"
#include "pen.h"
#include "scene.h"

namespace funnelras::render::internal {

/// The legend column's width in pixels for drawn runs `runs`, 0 when the image is too narrow
/// to hold one.
double LegendWidthFor(const Scenario& scenario, const SynthesisResult& result,
                      const std::vector<std::size_t>& runs, const SnapshotOptions& options);

/// The legend in a column `width` pixels wide (nothing when 0) at the image's right edge.
void DrawLegend(const Scenario& scenario, const SynthesisResult& result,
                const std::vector<std::size_t>& runs, const SnapshotOptions& options,
                double width, const Pen& pen, SceneGeometry* geometry);

}  // namespace funnelras::render::internal

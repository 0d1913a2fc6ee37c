#include "scene.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>

#include "axes.h"
#include "funnelras/model.h"
#include "legend.h"
#include "map_layer.h"
#include "world.h"

namespace funnelras::render::internal {
namespace {

std::vector<std::size_t> DrawnRuns(const SynthesisResult& result, const SnapshotOptions& options) {
  std::vector<std::size_t> runs;
  if (options.run) {
    runs.push_back(static_cast<std::size_t>(*options.run));
  } else {
    for (std::size_t k = 0; k < result.runs.size(); ++k) runs.push_back(k);
  }
  return runs;
}

std::vector<std::string> ComponentNames(const ControlAffineModel& model, int constrained) {
  const std::vector<int>& indices = model.constrained();
  std::vector<std::string> names;
  for (int k = 0; k < constrained; ++k) {
    const int index = k < static_cast<int>(indices.size()) ? indices[static_cast<std::size_t>(k)] : k;
    std::string name = "x_{";  // appended, not "x" + …: GCC 12 warns falsely (-Wrestrict) on that
    name += std::to_string(index + 1);
    name += '}';
    names.push_back(std::move(name));
  }
  return names;
}

// The state component of constrained component c (for reading trajectories).
int StateIndex(const ControlAffineModel& model, int c) {
  const std::vector<int>& indices = model.constrained();
  if (c < static_cast<int>(indices.size())) return indices[static_cast<std::size_t>(c)];
  return c;
}

}  // namespace

void Layout(const Problem& problem, const SynthesisResult& result,
            const SnapshotOptions& options, Frame* frame, Camera* camera) {
  const Scenario& scenario = problem.scenario();
  const std::vector<std::size_t> runs = DrawnRuns(result, options);
  double t_end = 0.0;
  for (std::size_t k : runs) {
    const auto& t = result.runs[k].trajectory.t;
    if (!t.empty() && std::isfinite(t.back())) t_end = std::max(t_end, t.back());
  }
  if (!(t_end > 0.0)) t_end = scenario.params.algorithm.horizon;
  if (!(t_end > 0.0) || !std::isfinite(t_end)) t_end = 1.0;
  *frame = FrameFor(scenario.state_space, options.components[0], options.components[1], t_end);
  *camera = FitCamera(*frame, options, LegendWidthFor(scenario, result, runs, options),
                      SizesFor(options.width, options.height).margin);
}

std::optional<SceneGeometry> BuildScene(const Problem& problem, const SynthesisResult& result,
                                        const SnapshotOptions& options,
                                        const StopCondition& stop) {
  const Scenario& scenario = problem.scenario();
  SceneGeometry geometry;
  Frame frame;
  Layout(problem, result, options, &frame, &geometry.camera);
  const std::vector<std::size_t> runs = DrawnRuns(result, options);
  const Pen pen(geometry.camera, SizesFor(options.width, options.height), SnapshotFont());
  DrawArena(scenario, frame, pen, &geometry);
  if (options.map) DrawMap(*options.map, frame, pen, &geometry);
  const int xi = StateIndex(problem.model(), frame.ci), xj = StateIndex(problem.model(), frame.cj);
  for (std::size_t k : runs) {
    if (stop.ShouldStop()) return std::nullopt;  // a run's tube is as long as its trajectory
    DrawRun(result.runs[k], k, xi, xj, frame, pen, &geometry);
  }
  DrawAxes(frame, ComponentNames(problem.model(), scenario.state_space.dimension()), pen, &geometry);
  DrawLegend(scenario, result, runs, options, LegendWidthFor(scenario, result, runs, options),
             pen, &geometry);
  return geometry;
}

}  // namespace funnelras::render::internal

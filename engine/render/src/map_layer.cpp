#include "map_layer.h"

#include <Eigen/Core>
#include <cstddef>

namespace funnelras::render::internal {

std::optional<Color> MapCellColor(RunStatus status) {
  switch (status) {
    case RunStatus::kSuccess: return Over(kMapSuccess, kFloor);
    case RunStatus::kFailed: return Over(kMapFailed, kFloor);
    case RunStatus::kStopped: return Over(kMapStopped, kFloor);
    case RunStatus::kNoPath: return Over(kMapNoPath, kFloor);
    case RunStatus::kRejected:
    case RunStatus::kNotAttempted: break;
  }
  return std::nullopt;
}

void DrawMap(const MapLayer& map, const Frame& frame, const Pen& pen, SceneGeometry* geometry) {
  const double di = (map.upper[0] - map.lower[0]) / map.n;
  const double dj = (map.upper[1] - map.lower[1]) / map.n;
  // The floor is a plane, so its depth is affine on screen: the cells are drawn in screen
  // space, half the lines' bias nearer than the floor and half farther than its grid lines.
  const double bias = 0.5 * kBias;
  for (std::size_t c = 0; c < map.cells.size(); ++c) {
    const std::optional<Color> color = MapCellColor(map.cells[c]);
    if (!color) continue;
    const auto n = static_cast<std::size_t>(map.n);
    const double i0 = map.lower[0] + static_cast<double>(c % n) * di;
    const double j0 = map.lower[1] + static_cast<double>(c / n) * dj;
    const Eigen::Vector3d corners[4] = {
        pen.Screen(frame.World(i0, j0, 0)), pen.Screen(frame.World(i0 + di, j0, 0)),
        pen.Screen(frame.World(i0 + di, j0 + dj, 0)), pen.Screen(frame.World(i0, j0 + dj, 0))};
    Vertex v[4];
    for (std::size_t k = 0; k < 4; ++k) {
      v[k] = pen.ClipVertex(corners[k].x(), corners[k].y(), corners[k].z() - bias, *color);
    }
    Pen::Triangle(&geometry->screen_opaque, v[0], v[1], v[2]);
    Pen::Triangle(&geometry->screen_opaque, v[0], v[2], v[3]);
  }
}

}  // namespace funnelras::render::internal

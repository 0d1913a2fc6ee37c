#include "world.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "funnelras/geometry.h"
#include "ticks.h"

namespace funnelras::render::internal {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

class World {
 public:
  World(const Frame& frame, const Pen& pen, SceneGeometry* geometry)
      : frame_(frame), pen_(pen), sizes_(pen.sizes()), geometry_(*geometry) {}

  Vector3d W(double xi, double xj, double t) const { return frame_.World(xi, xj, t); }

  void Floor() {
    const Vector3d none(0, 0, 0);  // a zero normal means unlit
    Pen::Quad(&geometry_.lit_opaque, W(frame_.lo_i, frame_.lo_j, 0), W(frame_.hi_i, frame_.lo_j, 0),
              W(frame_.hi_i, frame_.hi_j, 0), W(frame_.lo_i, frame_.hi_j, 0), none, kFloor);
    const double step_i = NiceStep(frame_.hi_i - frame_.lo_i, 5);
    const double step_j = NiceStep(frame_.hi_j - frame_.lo_j, 5);
    for (double v = std::ceil(frame_.lo_i / step_i) * step_i; v <= frame_.hi_i + 1e-9;
         v += step_i) {
      pen_.Ribbon(&geometry_.screen_opaque,
                  pen_.ScreenPolyline({W(v, frame_.lo_j, 0), W(v, frame_.hi_j, 0)}), sizes_.thin,
                  kGrid, kBias);
    }
    for (double v = std::ceil(frame_.lo_j / step_j) * step_j; v <= frame_.hi_j + 1e-9;
         v += step_j) {
      pen_.Ribbon(&geometry_.screen_opaque,
                  pen_.ScreenPolyline({W(frame_.lo_i, v, 0), W(frame_.hi_i, v, 0)}), sizes_.thin,
                  kGrid, kBias);
    }
    // The state-space prism X × [0, t_top], as a light wire frame.
    const double t = frame_.t_top;
    pen_.Ribbon(&geometry_.screen_opaque,
                pen_.ScreenPolyline({W(frame_.lo_i, frame_.lo_j, t), W(frame_.hi_i, frame_.lo_j, t),
                                     W(frame_.hi_i, frame_.hi_j, t), W(frame_.lo_i, frame_.hi_j, t),
                                     W(frame_.lo_i, frame_.lo_j, t)}),
                sizes_.thin, kFrame, kBias);
    for (auto [a, b] : {std::pair{frame_.lo_i, frame_.lo_j}, std::pair{frame_.hi_i, frame_.lo_j},
                        std::pair{frame_.hi_i, frame_.hi_j}, std::pair{frame_.lo_i, frame_.hi_j}}) {
      pen_.Ribbon(&geometry_.screen_opaque, pen_.ScreenPolyline({W(a, b, 0), W(a, b, t)}),
                  sizes_.thin, kFrame, kBias);
    }
  }

  // A prism over a convex footprint (counter-clockwise, in scenario coordinates) from t = 0 to
  // the top of the axis. `smooth` gives the sides vertex normals (cylinders).
  void Prism(const std::vector<Vector2d>& footprint, bool smooth, Color fill, Color edge,
             bool translucent) {
    auto* faces = translucent ? &geometry_.lit_translucent : &geometry_.lit_opaque;
    auto* lines = translucent ? &geometry_.screen_translucent : &geometry_.screen_opaque;
    const double t0 = 0.0;
    const double t1 = frame_.t_top;
    const std::size_t n = footprint.size();
    Vector2d centroid = Vector2d::Zero();
    for (const auto& p : footprint) centroid += p;
    centroid /= static_cast<double>(n);
    auto outward = [&](const Vector2d& p) {
      Vector3d d(p.x() - centroid.x(), p.y() - centroid.y(), 0);
      return d.normalized();
    };
    for (std::size_t k = 0; k < n; ++k) {
      const Vector2d& a = footprint[k];
      const Vector2d& b = footprint[(k + 1) % n];
      const Vector3d a0 = W(a.x(), a.y(), t0), b0 = W(b.x(), b.y(), t0);
      const Vector3d a1 = W(a.x(), a.y(), t1), b1 = W(b.x(), b.y(), t1);
      if (smooth) {
        const Vector3d na = outward(a), nb = outward(b);
        Pen::Triangle(faces, Pen::WorldVertex(a0, na, fill), Pen::WorldVertex(b0, nb, fill),
                      Pen::WorldVertex(b1, nb, fill));
        Pen::Triangle(faces, Pen::WorldVertex(a0, na, fill), Pen::WorldVertex(b1, nb, fill),
                      Pen::WorldVertex(a1, na, fill));
      } else {
        const Vector3d side = (b0 - a0).cross(a1 - a0).normalized();
        Pen::Quad(faces, a0, b0, b1, a1, side, fill);
      }
    }
    for (double t : {t0, t1}) {
      const Vector3d c = W(centroid.x(), centroid.y(), t);
      for (std::size_t k = 0; k < n; ++k) {
        const Vector2d& a = footprint[k];
        const Vector2d& b = footprint[(k + 1) % n];
        Pen::Triangle(faces, Pen::WorldVertex(c, Vector3d::UnitZ(), fill),
                      Pen::WorldVertex(W(a.x(), a.y(), t), Vector3d::UnitZ(), fill),
                      Pen::WorldVertex(W(b.x(), b.y(), t), Vector3d::UnitZ(), fill));
      }
      std::vector<Vector3d> loop;
      for (const auto& p : footprint) loop.push_back(W(p.x(), p.y(), t));
      loop.push_back(loop.front());
      pen_.Ribbon(lines, pen_.ScreenPolyline(loop), sizes_.thin, edge, kBias);
    }
    if (!smooth) {
      for (const auto& p : footprint) {
        pen_.Ribbon(lines, pen_.ScreenPolyline({W(p.x(), p.y(), t0), W(p.x(), p.y(), t1)}),
                    sizes_.thin, edge, kBias);
      }
    }
  }

  static std::vector<Vector2d> BoxFootprint(double lo_i, double lo_j, double hi_i, double hi_j) {
    return {{lo_i, lo_j}, {hi_i, lo_j}, {hi_i, hi_j}, {lo_i, hi_j}};
  }

  void Obstacles(const std::vector<Obstacle>& obstacles) {
    for (const auto& obstacle : obstacles) {
      const Shape& shape = *obstacle.shape;
      switch (shape.kind()) {
        case ShapeKind::kBall: {
          // The shadow of an n-ball on any plane of two axes is the disc of its radius.
          const auto& ball = static_cast<const BallShape&>(shape);
          std::vector<Vector2d> circle;
          for (int k = 0; k < 64; ++k) {
            const double a = 2.0 * std::numbers::pi * k / 64.0;
            circle.emplace_back(ball.center()[frame_.ci] + ball.radius() * std::cos(a),
                                ball.center()[frame_.cj] + ball.radius() * std::sin(a));
          }
          Prism(circle, true, kObstacle, kObstacleEdge, false);
          break;
        }
        case ShapeKind::kPolygon: {
          const auto& polygon = static_cast<const PolygonShape&>(shape);
          std::vector<Vector2d> vertices;
          for (const auto& v : polygon.vertices()) {
            vertices.emplace_back(v[frame_.ci], v[frame_.cj]);
          }
          // Drawn with the components swapped the orientation flips; keep it counter-clockwise.
          if (frame_.ci > frame_.cj) std::reverse(vertices.begin(), vertices.end());
          Prism(vertices, false, kObstacle, kObstacleEdge, false);
          break;
        }
        case ShapeKind::kBox:
        default: {
          const auto [lo_i, hi_i] = shape.Projection(frame_.ci);
          const auto [lo_j, hi_j] = shape.Projection(frame_.cj);
          Prism(BoxFootprint(lo_i, lo_j, hi_i, hi_j), false, kObstacle, kObstacleEdge, false);
          break;
        }
      }
    }
  }

  void Target(const Box& box) {
    if (box.dimension() <= std::max(frame_.ci, frame_.cj)) return;
    Prism(BoxFootprint(box.lower[frame_.ci], box.lower[frame_.cj], box.upper[frame_.ci],
                       box.upper[frame_.cj]),
          false, kTarget, kTargetEdge, true);
  }

  // Keeps the tube drawable when a circumvent pushes a bound far out of X.
  double ClampI(double v) const {
    const double pad = 0.05 * (frame_.hi_i - frame_.lo_i);
    return std::clamp(v, frame_.lo_i - pad, frame_.hi_i + pad);
  }
  double ClampJ(double v) const {
    const double pad = 0.05 * (frame_.hi_j - frame_.lo_j);
    return std::clamp(v, frame_.lo_j - pad, frame_.hi_j + pad);
  }

  // The funnel γ of one run over its samples [first, end): the box [γ_L, γ_U] of the two drawn
  // components over time.
  void Tube(const Trajectory& tr, std::size_t k, std::size_t first, std::size_t end) {
    const std::size_t n = std::min({tr.t.size(), tr.lower.size(), tr.upper.size(), end});
    if (n < first + 2) return;
    const auto ci = static_cast<Eigen::Index>(frame_.ci);
    const auto cj = static_cast<Eigen::Index>(frame_.cj);
    auto usable = [&](std::size_t s) {
      return tr.lower[s].size() > std::max(ci, cj) && tr.upper[s].size() > std::max(ci, cj) &&
             std::isfinite(tr.t[s]) && tr.lower[s].allFinite() && tr.upper[s].allFinite();
    };
    // A ring where the tube has moved visibly since the last one (a hundredth of X's half
    // side, a fiftieth of the time axis): the translucent walls are most of the drawing
    // work, and a ring per sample would redraw the flat start of the funnel hundreds of times.
    const double bound_step = 0.01 * frame_.scale;
    const double time_step = frame_.t_top / 50.0;
    std::vector<std::size_t> samples;
    for (std::size_t s = first; s < n; ++s) {
      if (!usable(s)) continue;
      if (!samples.empty() && s + 1 < n) {
        const std::size_t last = samples.back();
        const double moved = std::max({std::fabs(tr.lower[s][ci] - tr.lower[last][ci]),
                                       std::fabs(tr.upper[s][ci] - tr.upper[last][ci]),
                                       std::fabs(tr.lower[s][cj] - tr.lower[last][cj]),
                                       std::fabs(tr.upper[s][cj] - tr.upper[last][cj])});
        if (moved < bound_step && tr.t[s] - tr.t[last] < time_step) continue;
      }
      samples.push_back(s);
    }
    if (samples.size() < 2) return;

    auto corners = [&](std::size_t s) {
      const double li = ClampI(tr.lower[s][ci]), ui = ClampI(tr.upper[s][ci]);
      const double lj = ClampJ(tr.lower[s][cj]), uj = ClampJ(tr.upper[s][cj]);
      const double t = tr.t[s];
      return std::array<Vector3d, 4>{W(li, lj, t), W(ui, lj, t), W(ui, uj, t), W(li, uj, t)};
    };
    const Color color = RunColor(k);
    const Color fill = WithAlpha(color, kTubeAlpha);
    std::array<std::vector<Vector3d>, 4> edges;
    auto previous = corners(samples[0]);
    for (std::size_t c = 0; c < 4; ++c) edges[c].push_back(previous[c]);
    for (std::size_t q = 1; q < samples.size(); ++q) {
      const auto current = corners(samples[q]);
      for (std::size_t c = 0; c < 4; ++c) {
        const std::size_t d = (c + 1) % 4;
        Vector3d normal = (previous[d] - previous[c]).cross(current[c] - previous[c]);
        if (normal.norm() > 1e-12) {
          normal.normalize();
        } else {
          normal = Vector3d::UnitZ();
        }
        Pen::Quad(&geometry_.lit_translucent, previous[c], previous[d], current[d], current[c],
                  normal, fill);
        edges[c].push_back(current[c]);
      }
      previous = current;
    }
    const Color edge = WithAlpha(color, 0.55F);
    for (const auto& e : edges) {
      pen_.Ribbon(&geometry_.screen_translucent, pen_.ScreenPolyline(e), sizes_.thin, edge, kBias);
    }
    // Cross-sections at the time ticks show how the funnel closes and where it bends.
    std::size_t q = 0;
    const double t_first =
        std::max(frame_.t_step, std::ceil(tr.t[samples.front()] / frame_.t_step) * frame_.t_step);
    for (double t = t_first; t < tr.t[samples.back()]; t += frame_.t_step) {
      while (q + 1 < samples.size() && tr.t[samples[q + 1]] < t) ++q;
      const auto section = corners(samples[q]);
      pen_.Ribbon(&geometry_.screen_translucent,
                  pen_.ScreenPolyline({section[0], section[1], section[2], section[3], section[0]}),
                  sizes_.thin, WithAlpha(color, 0.45F), kBias);
    }
    // The final box, where the tube ends.
    pen_.Ribbon(
        &geometry_.screen_translucent,
        pen_.ScreenPolyline({previous[0], previous[1], previous[2], previous[3], previous[0]}),
        sizes_.thin, edge, kBias);
  }

  // A guided run's funnel a leg, each over its own samples: the switching state is written
  // twice with the two legs' funnels, and one tube through both would stretch a skin across the
  // jump. Any other run's funnel is one tube.
  void Tubes(const RunResult& run, std::size_t k) {
    if (run.legs.empty()) {
      Tube(run.trajectory, k, 0, run.trajectory.t.size());
      return;
    }
    for (const Leg& leg : run.legs) Tube(run.trajectory, k, leg.first_sample, leg.last_sample + 1);
  }

  // Each leg's target as a dashed box outline over the leg's time span [t_begin, t_switch]
  // (the studio's dashed box), and a ring at the state where the run switches to the next leg.
  void Legs(const RunResult& run, std::size_t k, int state_i, int state_j) {
    const Color color = RunColor(k);
    const Color outline = LegTargetColor(k);
    const auto ci = static_cast<Eigen::Index>(frame_.ci);
    const auto cj = static_cast<Eigen::Index>(frame_.cj);
    const auto time = [&](double t) { return std::clamp(t, 0.0, frame_.t_top); };
    for (const Leg& leg : run.legs) {
      const Box& b = leg.target;
      if (b.dimension() <= std::max(ci, cj)) continue;
      const double li = ClampI(b.lower[ci]), ui = ClampI(b.upper[ci]);
      const double lj = ClampJ(b.lower[cj]), uj = ClampJ(b.upper[cj]);
      const double t0 = time(leg.t_begin), t1 = time(leg.t_switch);
      std::vector<std::vector<Vector3d>> edges;
      for (double t : {t0, t1}) {
        edges.push_back({W(li, lj, t), W(ui, lj, t), W(ui, uj, t), W(li, uj, t), W(li, lj, t)});
      }
      for (auto [a, c] :
           {std::pair{li, lj}, std::pair{ui, lj}, std::pair{ui, uj}, std::pair{li, uj}}) {
        edges.push_back({W(a, c, t0), W(a, c, t1)});
      }
      for (const auto& edge : edges) {
        for (const auto& dash :
             Pen::Dashes(pen_.ScreenPolyline(edge), 2.5 * sizes_.line, 1.8 * sizes_.line)) {
          pen_.Ribbon(&geometry_.screen_opaque, dash, sizes_.thin, outline, kBias);
        }
      }
    }
    const auto& tr = run.trajectory;
    const auto xi = static_cast<Eigen::Index>(state_i);
    const auto xj = static_cast<Eigen::Index>(state_j);
    for (std::size_t l = 0; l + 1 < run.legs.size(); ++l) {
      const std::size_t s = run.legs[l].last_sample;
      if (s >= tr.x.size() || s >= tr.t.size() || tr.x[s].size() <= std::max(xi, xj)) continue;
      pen_.Marker(&geometry_.screen_opaque, W(tr.x[s][xi], tr.x[s][xj], time(tr.t[s])), 0,
                  kSwitchRadius * sizes_.line, kWhite, color, 2.0 * kBias);
    }
  }

  void Path(const RunResult& run, std::size_t k, int state_i, int state_j) {
    const auto& tr = run.trajectory;
    const std::size_t n = std::min(tr.t.size(), tr.x.size());
    if (n == 0) return;
    const auto xi = static_cast<Eigen::Index>(state_i);
    const auto xj = static_cast<Eigen::Index>(state_j);
    std::vector<Vector3d> path, shadow;
    for (std::size_t s = 0; s < n; ++s) {
      if (tr.x[s].size() <= std::max(xi, xj)) continue;
      path.push_back(W(tr.x[s][xi], tr.x[s][xj], tr.t[s]));
      shadow.push_back(W(tr.x[s][xi], tr.x[s][xj], 0.0));
    }
    if (path.empty()) return;
    const Color color = RunColor(k);
    const bool failed = run.status != RunStatus::kSuccess;
    // Its shadow on the floor is the path in the plane, as in the paper's 2-D panels.
    pen_.Ribbon(&geometry_.screen_opaque, pen_.ScreenPolyline(shadow), 0.6 * sizes_.line,
                Mix(color, kWhite, 0.55F), 2.0 * kBias);
    const auto screen = pen_.ScreenPolyline(path);
    if (failed) {
      for (const auto& dash : Pen::Dashes(screen, 4.0 * sizes_.line, 2.5 * sizes_.line)) {
        pen_.Ribbon(&geometry_.screen_opaque, dash, sizes_.line, color, kBias);
      }
    } else {
      pen_.Ribbon(&geometry_.screen_opaque, screen, sizes_.line, color, kBias);
    }
    pen_.Marker(&geometry_.screen_opaque, path.front(), k, 1.6 * sizes_.line, color, kInk, kBias);
    if (failed) {
      const Vector3d end = pen_.Screen(path.back());
      pen_.Cross(&geometry_.overlay, end.x(), end.y(), 2.2 * sizes_.line, sizes_.line, kFailed);
    }
  }

 private:
  const Frame& frame_;
  const Pen& pen_;
  const Sizes& sizes_;
  SceneGeometry& geometry_;
};

}  // namespace

void DrawArena(const Scenario& scenario, const Frame& frame, const Pen& pen,
               SceneGeometry* geometry) {
  World world(frame, pen, geometry);
  world.Floor();
  world.Obstacles(scenario.obstacles);
  world.Target(scenario.target.box);
}

void DrawRun(const RunResult& run, std::size_t k, int xi, int xj, const Frame& frame,
             const Pen& pen, SceneGeometry* geometry) {
  World world(frame, pen, geometry);
  world.Tubes(run, k);
  world.Path(run, k, xi, xj);
  world.Legs(run, k, xi, xj);
}

}  // namespace funnelras::render::internal

#include "axes.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>

#include "ticks.h"

namespace funnelras::render::internal {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

class Axes {
 public:
  Axes(const Frame& frame, const std::vector<std::string>& names, const Pen& pen,
       SceneGeometry* geometry)
      : frame_(frame), names_(names), pen_(pen), sizes_(pen.sizes()), geometry_(*geometry) {}

  void Draw() {
    const double step_i = NiceStep(frame_.hi_i - frame_.lo_i, 5);
    const double step_j = NiceStep(frame_.hi_j - frame_.lo_j, 5);
    const std::string name_i = names_[static_cast<std::size_t>(frame_.ci)];
    const std::string name_j = names_[static_cast<std::size_t>(frame_.cj)];
    const double mid_i = 0.5 * (frame_.lo_i + frame_.hi_i),
                 mid_j = 0.5 * (frame_.lo_j + frame_.hi_j);
    const Vector3d floor_centre = W(mid_i, mid_j, 0);
    // The floor's axes run along its edges nearest the eye, so nothing stands in front of
    // their labels; the time axis stands at the floor's leftmost corner on screen.
    const Vector3d& eye = pen_.camera().eye_direction;
    const double edge_j = eye.y() > 1e-6 ? frame_.hi_j : frame_.lo_j;  // where the x_i axis runs
    const double edge_i = eye.x() > 1e-6 ? frame_.hi_i : frame_.lo_i;  // where the x_j axis runs
    Axis(
        W(frame_.lo_i, edge_j, 0), W(frame_.hi_i, edge_j, 0), frame_.lo_i, frame_.hi_i, step_i,
        name_i, [&](double v) { return W(v, edge_j, 0); }, floor_centre, true);
    Axis(
        W(edge_i, frame_.lo_j, 0), W(edge_i, frame_.hi_j, 0), frame_.lo_j, frame_.hi_j, step_j,
        name_j, [&](double v) { return W(edge_i, v, 0); }, floor_centre, false);
    double corner_i = frame_.lo_i, corner_j = frame_.lo_j, leftmost = 1e300;
    for (double ci : {frame_.lo_i, frame_.hi_i}) {
      for (double cj : {frame_.lo_j, frame_.hi_j}) {
        const double x = pen_.Screen(W(ci, cj, 0)).x();
        if (x < leftmost - 1e-6) {
          leftmost = x;
          corner_i = ci;
          corner_j = cj;
        }
      }
    }
    Axis(
        W(corner_i, corner_j, 0), W(corner_i, corner_j, frame_.t_top), 0.0, frame_.t_top,
        frame_.t_step, "t", [&](double v) { return W(corner_i, corner_j, v); },
        W(mid_i, mid_j, 0.5 * frame_.t_top), false);
  }

 private:
  // One axis: its line, ticks and labels on the side away from the scene, and its name.
  // `keep_from` is the point labels keep away from: the floor's centre for the floor's axes,
  // the scene's for the time axis. The origin's label is the first axis's only, so the
  // corner where all three meet reads "0" once.
  void Axis(const Vector3d& from, const Vector3d& to, double lo, double hi, double step,
            const std::string& name, const std::function<Vector3d(double)>& at,
            const Vector3d& keep_from, bool label_origin) {
    const Vector3d a = pen_.Screen(from), b = pen_.Screen(to);
    Vector2d direction = b.head<2>() - a.head<2>();
    const double length = direction.norm();
    if (length < 24.0) return;  // seen end on (the t axis from the top): nothing to read
    direction /= length;
    Vector2d away(-direction.y(), direction.x());
    const Vector3d mid = pen_.Screen(keep_from);
    if (away.dot(0.5 * (a.head<2>() + b.head<2>()) - mid.head<2>()) < 0) away = -away;
    pen_.Ribbon(&geometry_.screen_opaque, {a, b}, sizes_.axis, kInk, 2.0 * kBias);
    double label_extent = 0;
    for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) {
      const Vector3d s = pen_.Screen(at(v));
      const Vector2d tip = s.head<2>() + away * sizes_.tick;
      pen_.Ribbon(&geometry_.screen_opaque, {s, Vector3d(tip.x(), tip.y(), s.z())}, sizes_.axis,
                  kInk, 2.0 * kBias);
      if (!label_origin && std::fabs(v - lo) < 1e-9 * step) continue;
      const RichText label = Plain(TickLabel(v, step));
      const double w = pen_.TextWidth(label), h = pen_.TextHeight();
      const double extent = 0.5 * (std::fabs(away.x()) * w + std::fabs(away.y()) * h);
      label_extent = std::max(label_extent, 2.0 * extent);
      const Vector2d centre = tip + away * (0.5 * sizes_.tick + extent);
      pen_.Text(&geometry_.text, centre.x() - 0.5 * w, centre.y() - 0.5 * h, label, kInk);
    }
    const RichText label = Math(name);
    const double w = pen_.TextWidth(label), h = pen_.TextHeight();
    const double extent = 0.5 * (std::fabs(away.x()) * w + std::fabs(away.y()) * h);
    const Vector2d centre = 0.5 * (a.head<2>() + b.head<2>()) +
                            away * (1.5 * sizes_.tick + label_extent + 1.1 * h + extent);
    pen_.Text(&geometry_.text, centre.x() - 0.5 * w, centre.y() - 0.5 * h, label, kInk);
  }

  Vector3d W(double xi, double xj, double t) const { return frame_.World(xi, xj, t); }

  const Frame& frame_;
  const std::vector<std::string>& names_;
  const Pen& pen_;
  const Sizes& sizes_;
  SceneGeometry& geometry_;
};

}  // namespace

void DrawAxes(const Frame& frame, const std::vector<std::string>& names, const Pen& pen,
              SceneGeometry* geometry) {
  Axes(frame, names, pen, geometry).Draw();
}

}  // namespace funnelras::render::internal

#include "camera.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "ticks.h"

namespace funnelras::render::internal {
namespace {

using Eigen::Vector3d;
using Eigen::Vector4d;

double Radians(double degrees) { return degrees * std::numbers::pi / 180.0; }

}  // namespace

Eigen::Vector3d Frame::World(double xi, double xj, double t) const {
  // t / t_top first: kTubeHeight · t overflows for t near the largest double.
  return {(xi - center_i) / scale, (xj - center_j) / scale, kTubeHeight * (t / t_top)};
}

Frame FrameFor(const Box& state_space, int ci, int cj, double t_end) {
  Frame frame;
  frame.ci = ci;
  frame.cj = cj;
  const Box& x = state_space;
  frame.lo_i = x.lower[frame.ci];
  frame.hi_i = x.upper[frame.ci];
  frame.lo_j = x.lower[frame.cj];
  frame.hi_j = x.upper[frame.cj];
  frame.center_i = 0.5 * (frame.lo_i + frame.hi_i);
  frame.center_j = 0.5 * (frame.lo_j + frame.hi_j);
  frame.scale = 0.5 * std::max(frame.hi_i - frame.lo_i, frame.hi_j - frame.lo_j);
  if (!(frame.scale > 0)) frame.scale = 1.0;
  frame.t_step = NiceStep(t_end, 4);
  frame.t_top = std::max(frame.t_step, std::ceil(t_end / frame.t_step - 1e-9) * frame.t_step);
  return frame;
}

Camera FitCamera(const Frame& frame, const SnapshotOptions& options, double legend, double margin) {
  Camera camera;
  double azimuth = -60.0, elevation = 25.0;
  switch (options.view) {
    case ViewPreset::kIso: break;
    case ViewPreset::kTop:
      azimuth = -90.0;
      elevation = 90.0;
      break;
    case ViewPreset::kSide:
      azimuth = -90.0;
      elevation = 0.0;
      break;
  }
  // Any finite azimuth is a direction: reduced to one turn first, since the radians of
  // ±1.8e308 degrees overflow to infinity and the camera to NaN.
  if (options.azimuth) azimuth = std::fmod(*options.azimuth, 360.0);
  if (options.elevation) elevation = *options.elevation;
  const double a = Radians(azimuth), e = Radians(elevation);
  const Vector3d eye(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
  const Vector3d right(-std::sin(a), std::cos(a), 0.0);
  const Vector3d up = right.cross(-eye);
  camera.eye_direction = eye;
  // Light from the eye, raised: caps read brighter than walls, and straight from above a
  // cap shows its own colour.
  camera.light_direction = (eye + Vector3d(0, 0, 0.8)).normalized();
  camera.width = options.width;
  camera.height = options.height;

  // Fit the scene's box into the image, leaving room for labels and the legend.
  const Vector3d lo = frame.World(frame.lo_i, frame.lo_j, 0.0);
  const Vector3d hi = frame.World(frame.hi_i, frame.hi_j, frame.t_top);
  double a_min = 1e300, a_max = -1e300, b_min = 1e300, b_max = -1e300, c_min = 1e300,
         c_max = -1e300;
  for (int corner = 0; corner < 8; ++corner) {
    const Vector3d p((corner & 1) ? hi.x() : lo.x(), (corner & 2) ? hi.y() : lo.y(),
                     (corner & 4) ? hi.z() : lo.z());
    a_min = std::min(a_min, right.dot(p));
    a_max = std::max(a_max, right.dot(p));
    b_min = std::min(b_min, up.dot(p));
    b_max = std::max(b_max, up.dot(p));
    c_min = std::min(c_min, eye.dot(p));
    c_max = std::max(c_max, eye.dot(p));
  }
  margin = std::min(margin, 0.2 * std::min(options.width, options.height));
  const double area_w = std::max(1.0, options.width - legend - 2.0 * margin);
  const double area_h = std::max(1.0, options.height - 2.0 * margin);
  const double extent_a = std::max(1e-9, a_max - a_min);
  const double extent_b = std::max(1e-9, b_max - b_min);
  const double ppu = std::min(area_w / extent_a, area_h / extent_b);
  const double centre_x = margin + 0.5 * area_w;
  const double centre_y = margin + 0.5 * area_h;
  const double a_mid = 0.5 * (a_min + a_max), b_mid = 0.5 * (b_min + b_max);
  const double c_mid = 0.5 * (c_min + c_max);
  const double c_half = 0.6 * std::max(1e-6, c_max - c_min) + 0.05;

  // pixel_x = centre_x + ppu (right·p − a_mid); pixel_y (down) = centre_y − ppu (up·p − b_mid);
  // ndc from pixels; depth: nearer the eye is smaller.
  Eigen::Matrix4d view = Eigen::Matrix4d::Zero();
  const double sx = 2.0 * ppu / options.width, sy = 2.0 * ppu / options.height;
  const double ox = 2.0 * centre_x / options.width - 1.0;
  const double oy = 1.0 - 2.0 * centre_y / options.height;
  view.row(0) << sx * right.x(), sx * right.y(), sx * right.z(), ox - sx * a_mid;
  view.row(1) << sy * up.x(), sy * up.y(), sy * up.z(), oy - sy * b_mid;
  view.row(2) << -eye.x() / c_half, -eye.y() / c_half, -eye.z() / c_half, c_mid / c_half;
  view.row(3) << 0, 0, 0, 1;
  camera.view_projection = view;
  return camera;
}

Eigen::Vector3d ToScreen(const Camera& camera, const Eigen::Vector3d& world) {
  const Vector4d clip = camera.view_projection * world.homogeneous();
  const double x = (clip.x() / clip.w() + 1.0) * 0.5 * camera.width;
  const double y = (1.0 - clip.y() / clip.w()) * 0.5 * camera.height;
  return {x, y, clip.z() / clip.w()};
}

Eigen::Vector2d ToPixel(const Camera& camera, const Eigen::Vector3d& world) {
  return ToScreen(camera, world).head<2>();
}

}  // namespace funnelras::render::internal

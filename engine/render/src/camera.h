#pragma once
// The world frame and the camera onto it.
//
// World frame: u = (x_i − c_i)/s, v = (x_j − c_j)/s with s half the longer side of X, so X
// spans [−1, 1] on its longer side; w = H t / t_top, the time axis vertical, H = kTubeHeight.

#include <Eigen/Core>

#include "funnelras/render.h"

namespace funnelras::render::internal {

inline constexpr double kTubeHeight = 1.6;

/// How scenario coordinates map to the world frame.
struct Frame {
  int ci = 0, cj = 1;           // constrained components drawn
  double lo_i = -1.0, hi_i = 1.0, lo_j = -1.0, hi_j = 1.0;  // X's sides along them
  double center_i = 0.0, center_j = 0.0, scale = 1.0;
  double t_top = 1.0;           // time at the top of the axis
  double t_step = 1.0;          // tick step of the time axis
  Eigen::Vector3d World(double xi, double xj, double t) const;
};

struct Camera {
  Eigen::Matrix4d view_projection = Eigen::Matrix4d::Identity();  // world → clip (orthographic)
  Eigen::Vector3d eye_direction = Eigen::Vector3d::UnitZ();       // unit, towards the eye
  Eigen::Vector3d light_direction = Eigen::Vector3d::UnitZ();     // unit
  int width = 1;
  int height = 1;
};

/// The frame of components `ci`, `cj` of `state_space`, its time axis long enough for `t_end`
/// (@pre t_end positive and finite) and ending on a tick.
Frame FrameFor(const Box& state_space, int ci, int cj, double t_end);

/// The camera of the options' view (preset, azimuth, elevation) that fits the frame's prism
/// X × [0, t_top] into the image, leaving `margin` pixels (at most a fifth of the image's
/// shorter side) all round and `legend` pixels more on the right.
Camera FitCamera(const Frame& frame, const SnapshotOptions& options, double legend,
                 double margin);

/// Pixel position (column, row from the top) and NDC depth of a world point.
Eigen::Vector3d ToScreen(const Camera& camera, const Eigen::Vector3d& world);

/// Pixel position (column, row from the top) of a world point.
Eigen::Vector2d ToPixel(const Camera& camera, const Eigen::Vector3d& world);

}  // namespace funnelras::render::internal

#pragma once
// The snapshot's scene as triangle lists, with no GL: the camera fit, the world geometry
// (floor, prisms, the funnel tube) and the screen-space geometry (thick lines, markers, text,
// legend) already in clip coordinates.
//
// World frame: u = (x_i − c_i)/s, v = (x_j − c_j)/s with s half the longer side of X, so X
// spans [−1, 1] on its longer side; w = H t / t_top, the time axis vertical, H = kTubeHeight.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "funnelras/render.h"

namespace funnelras::render::internal {

/// One vertex of every pass: lit passes read position.xyz as a world point and light it with
/// the normal; screen passes read position as clip coordinates and ignore the normal.
struct Vertex {
  float position[4];
  float normal[3];
  float color[4];
};

inline constexpr double kTubeHeight = 1.6;

struct Camera {
  Eigen::Matrix4d view_projection = Eigen::Matrix4d::Identity();  // world → clip (orthographic)
  Eigen::Vector3d eye_direction = Eigen::Vector3d::UnitZ();       // unit, towards the eye
  Eigen::Vector3d light_direction = Eigen::Vector3d::UnitZ();     // unit
  int width = 1;
  int height = 1;
};

/// How scenario coordinates map to the world frame.
struct Frame {
  int ci = 0, cj = 1;           // constrained components drawn
  double center_i = 0.0, center_j = 0.0, scale = 1.0;
  double t_top = 1.0;           // time at the top of the axis
  double t_step = 1.0;          // tick step of the time axis
  Eigen::Vector3d World(double xi, double xj, double t) const;
};

struct SceneGeometry {
  Camera camera;
  std::vector<Vertex> lit_opaque;        // world, lit, depth-tested and written
  std::vector<Vertex> screen_opaque;     // clip, depth-tested and written
  std::vector<Vertex> lit_translucent;   // world, lit, blended, depth-tested, not written
  std::vector<Vertex> screen_translucent;// clip, blended, depth-tested, not written
  std::vector<Vertex> overlay;           // clip, blended, on top of everything
  std::array<float, 4> background = {1.0F, 1.0F, 1.0F, 1.0F};
};

/// Lays out and builds the scene. @pre CheckOptions(options, problem.scenario(), result) is
/// empty.
SceneGeometry BuildScene(const Problem& problem, const SynthesisResult& result,
                         const SnapshotOptions& options);

/// The frame and camera alone (what BuildScene uses), for image positions.
void Layout(const Problem& problem, const SynthesisResult& result,
            const SnapshotOptions& options, Frame* frame, Camera* camera);

/// Pixel position (column, row from the top) of a world point.
Eigen::Vector2d ToPixel(const Camera& camera, const Eigen::Vector3d& world);

}  // namespace funnelras::render::internal

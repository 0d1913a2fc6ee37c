#pragma once
// The snapshot's scene as triangle lists, with no GL: the camera fit, the world geometry
// (floor, prisms, the funnel tube) and the screen-space geometry (thick lines, markers, text,
// legend) already in clip coordinates. The world frame is camera.h's.

#include <array>
#include <optional>
#include <vector>

#include "camera.h"
#include "funnelras/render.h"
#include "pen.h"

namespace funnelras::render::internal {

struct SceneGeometry {
  Camera camera;
  std::vector<Vertex> lit_opaque;        // world, lit, depth-tested and written
  std::vector<Vertex> screen_opaque;     // clip, depth-tested and written
  std::vector<Vertex> lit_translucent;   // world, lit, blended, depth-tested, not written
  std::vector<Vertex> screen_translucent;// clip, blended, depth-tested, not written
  std::vector<Vertex> overlay;           // clip, blended, on top of everything
  std::vector<TextBitmap> text;          // blended onto the image after the draw
  std::array<float, 4> background = {1.0F, 1.0F, 1.0F, 1.0F};
};

/// Lays out and builds the scene, or nothing once `stop` fires (polled before each run's
/// geometry). @pre CheckOptions(options, problem.scenario(), result) is empty.
std::optional<SceneGeometry> BuildScene(const Problem& problem, const SynthesisResult& result,
                                        const SnapshotOptions& options,
                                        const StopCondition& stop = {});

/// The frame and camera alone (what BuildScene uses), for image positions.
void Layout(const Problem& problem, const SynthesisResult& result,
            const SnapshotOptions& options, Frame* frame, Camera* camera);

}  // namespace funnelras::render::internal

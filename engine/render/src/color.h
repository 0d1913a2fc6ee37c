#pragma once
// The snapshot's palette: a colour per thing drawn, and a cycle of colours for the runs.

#include <cstddef>

namespace funnelras::render::internal {

struct Color {
  float r, g, b, a;
};

inline Color WithAlpha(Color c, float a) { return {c.r, c.g, c.b, a}; }
inline Color Mix(Color c, Color d, float k) {
  return {c.r + (d.r - c.r) * k, c.g + (d.g - c.g) * k, c.b + (d.b - c.b) * k,
          c.a + (d.a - c.a) * k};
}

// The paper's Fig. 2 names T1 blue, T2 green, T3 magenta; further runs continue the cycle.
inline constexpr Color kRunColors[] = {
    {0.12F, 0.30F, 0.85F, 1.0F}, {0.10F, 0.62F, 0.20F, 1.0F}, {0.80F, 0.15F, 0.75F, 1.0F},
    {0.95F, 0.50F, 0.05F, 1.0F}, {0.05F, 0.65F, 0.70F, 1.0F}, {0.55F, 0.35F, 0.15F, 1.0F},
    {0.45F, 0.20F, 0.80F, 1.0F}, {0.40F, 0.40F, 0.40F, 1.0F}};
inline constexpr Color kObstacle = {0.50F, 0.53F, 0.60F, 1.0F};
inline constexpr Color kObstacleEdge = {0.22F, 0.24F, 0.28F, 1.0F};
inline constexpr Color kTarget = {0.98F, 0.72F, 0.15F, 0.38F};
inline constexpr Color kTargetEdge = {0.80F, 0.52F, 0.02F, 0.9F};
inline constexpr Color kFloor = {0.93F, 0.94F, 0.96F, 1.0F};
inline constexpr Color kGrid = {0.80F, 0.82F, 0.86F, 1.0F};
inline constexpr Color kFrame = {0.70F, 0.72F, 0.76F, 1.0F};
inline constexpr Color kInk = {0.10F, 0.10F, 0.12F, 1.0F};
inline constexpr Color kFailed = {0.88F, 0.08F, 0.08F, 1.0F};
inline constexpr Color kWhite = {1.0F, 1.0F, 1.0F, 1.0F};
inline constexpr float kTubeAlpha = 0.16F;
// A map's cells by outcome: the studio's colours (web/src/map-layer.js), drawn over the floor.
inline constexpr Color kMapSuccess = {46 / 255.0F, 160 / 255.0F, 67 / 255.0F, 120 / 255.0F};
inline constexpr Color kMapFailed = {214 / 255.0F, 39 / 255.0F, 40 / 255.0F, 120 / 255.0F};
inline constexpr Color kMapStopped = {130 / 255.0F, 130 / 255.0F, 130 / 255.0F, 110 / 255.0F};
inline constexpr Color kMapNoPath = {60 / 255.0F, 40 / 255.0F, 110 / 255.0F, 120 / 255.0F};

// A switching ring's radius in trajectory widths (issue 19's legs).
inline constexpr double kSwitchRadius = 1.3;

/// `c` as it shows over an opaque `under`, opaque.
inline Color Over(Color c, Color under) { return WithAlpha(Mix(under, c, c.a), under.a); }

inline Color RunColor(std::size_t index) {
  return kRunColors[index % (sizeof kRunColors / sizeof kRunColors[0])];
}

/// The dashed outline of run `index`'s leg targets: its colour, darker.
inline Color LegTargetColor(std::size_t index) { return Mix(RunColor(index), kInk, 0.35F); }

}  // namespace funnelras::render::internal

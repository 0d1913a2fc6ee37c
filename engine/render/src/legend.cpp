#include "legend.h"

#include <Eigen/Core>
#include <algorithm>
#include <cctype>
#include <string>

#include "font.h"

namespace funnelras::render::internal {
namespace {

using Eigen::Vector3d;

struct LegendEntry {
  enum Kind { kRun, kSwatch, kTitle } kind;
  std::string text;
  Color color;
  std::size_t run = 0;
  bool failed = false;
};

std::vector<LegendEntry> LegendEntries(const Scenario& scenario, const SynthesisResult& result,
                                       const std::vector<std::size_t>& runs, bool has_target) {
  std::vector<LegendEntry> entries;
  if (!scenario.name.empty()) {
    std::string title = scenario.name.substr(0, 24);
    // Capitals throughout: the font's lowercase x and t are for the axis names.
    for (char& c : title) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    entries.push_back({LegendEntry::kTitle, title, kInk});
  }
  for (std::size_t k : runs) {
    const RunResult& run = result.runs[k];
    std::string text = "RUN " + std::to_string(k) + " ";
    switch (run.status) {
      case RunStatus::kSuccess: text += "SUCCESS"; break;
      case RunStatus::kFailed:
      case RunStatus::kStopped: text += "FAILED"; break;
      case RunStatus::kRejected: text += "REJECTED"; break;
      case RunStatus::kNotAttempted: text += "NOT ATTEMPTED"; break;
    }
    entries.push_back({LegendEntry::kRun, text, RunColor(k), k, run.status != RunStatus::kSuccess});
  }
  entries.push_back(
      {LegendEntry::kSwatch, "FUNNEL", WithAlpha(RunColor(runs.empty() ? 0 : runs[0]), 0.35F)});
  if (has_target) entries.push_back({LegendEntry::kSwatch, "TARGET", kTarget});
  if (!scenario.obstacles.empty()) entries.push_back({LegendEntry::kSwatch, "OBSTACLE", kObstacle});
  return entries;
}

constexpr double kSwatchColumns = 16.0;  // font pixels of the sample line or box before text

double LegendWidth(const std::vector<LegendEntry>& entries, int glyph) {
  int columns = 0;
  for (const auto& entry : entries) {
    const double extra = entry.kind == LegendEntry::kTitle ? 0.0 : kSwatchColumns + 3.0;
    columns = std::max(columns, static_cast<int>(extra) + TextColumns(entry.text));
  }
  return (columns + 8.0) * glyph;
}

}  // namespace

double LegendWidthFor(const Scenario& scenario, const SynthesisResult& result,
                      const std::vector<std::size_t>& runs, const SnapshotOptions& options) {
  const Sizes m = SizesFor(options.width, options.height);
  const double width = LegendWidth(LegendEntries(scenario, result, runs, true), m.glyph);
  if (width > 0.4 * options.width) return 0.0;
  return width;
}

void DrawLegend(const Scenario& scenario, const SynthesisResult& result,
                const std::vector<std::size_t>& runs, const SnapshotOptions& options, double width,
                const Pen& pen, SceneGeometry* geometry) {
  if (width <= 0) return;
  const Sizes& sizes = pen.sizes();
  const auto entries = LegendEntries(scenario, result, runs, true);
  const double g = sizes.glyph;
  const double x0 = options.width - width + 2.0 * g;
  double y = 0.5 * sizes.margin;
  const double row = 2.0 * pen.TextHeight();
  const double swatch = kSwatchColumns * g;
  for (const auto& entry : entries) {
    const double text_x = entry.kind == LegendEntry::kTitle ? x0 : x0 + swatch + 3.0 * g;
    const double cy = y + 0.5 * pen.TextHeight();
    switch (entry.kind) {
      case LegendEntry::kTitle: break;
      case LegendEntry::kRun: {
        const std::vector<Vector3d> line = {{x0, cy, 0}, {x0 + swatch, cy, 0}};
        if (entry.failed) {
          for (const auto& dash : Pen::Dashes(line, 4.0 * sizes.line, 2.5 * sizes.line)) {
            pen.Ribbon(&geometry->overlay, dash, sizes.line, entry.color, 0);
          }
          pen.Cross(&geometry->overlay, x0 + 0.8 * swatch, cy, 1.4 * sizes.line, 0.8 * sizes.line,
                    kFailed);
        } else {
          pen.Ribbon(&geometry->overlay, line, sizes.line, entry.color, 0);
        }
        pen.FlatMarker(&geometry->overlay, x0 + (entry.failed ? 0.3 : 0.5) * swatch, cy, entry.run,
                       1.4 * sizes.line, entry.color);
        break;
      }
      case LegendEntry::kSwatch:
        pen.Rect(&geometry->overlay, x0, cy - 0.45 * pen.TextHeight(), x0 + swatch,
                 cy + 0.45 * pen.TextHeight(), entry.color);
        break;
    }
    pen.Text(&geometry->overlay, text_x, y, entry.text, kInk);
    y += row;
  }
}

}  // namespace funnelras::render::internal

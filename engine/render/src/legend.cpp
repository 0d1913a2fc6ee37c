#include "legend.h"

#include <Eigen/Core>
#include <algorithm>
#include <iomanip>
#include <sstream>
#include <string>

#include "font.h"
#include "map_layer.h"

namespace funnelras::render::internal {
namespace {

using Eigen::Vector3d;

struct LegendEntry {
  enum Kind { kRun, kSwatch, kTitle, kNote, kLegTarget, kSwitch } kind;
  RichText text;
  Color color;
  std::size_t run = 0;
  bool failed = false;
};

// At most `count` characters of `text` (UTF-8), so a long name cannot take the image.
std::string Truncated(const std::string& text, std::size_t count) {
  std::size_t at = 0;
  for (std::size_t k = 0; k < count && at < text.size(); ++k) {
    ++at;
    while (at < text.size() && (static_cast<unsigned char>(text[at]) & 0xC0U) == 0x80U) ++at;
  }
  return text.substr(0, at);
}

std::string Number(double value) {
  std::ostringstream out;
  out << std::setprecision(4) << value;
  return out.str();
}

std::vector<LegendEntry> LegendEntries(const Scenario& scenario, const SynthesisResult& result,
                                       const std::vector<std::size_t>& runs,
                                       const std::optional<MapLayer>& map) {
  std::vector<LegendEntry> entries;
  if (!scenario.name.empty()) {
    entries.push_back({LegendEntry::kTitle, Plain(Truncated(scenario.name, 28)), kInk});
  }
  for (std::size_t k : runs) {
    const RunResult& run = result.runs[k];
    std::string text = "run " + std::to_string(k) + ": ";
    switch (run.status) {
      case RunStatus::kSuccess: text += "success"; break;
      case RunStatus::kFailed:
      case RunStatus::kStopped: text += "failed"; break;
      case RunStatus::kRejected: text += "rejected"; break;
      case RunStatus::kNotAttempted: text += "not attempted"; break;
      case RunStatus::kNoPath: text += "no path"; break;
    }
    entries.push_back(
        {LegendEntry::kRun, Plain(text), RunColor(k), k, run.status != RunStatus::kSuccess});
  }
  // The tube drawn is the funnel after its circumvents, [γ_L, γ_U] (eqn:bump1), about the
  // reach funnel ρ of eqn:ppc.
  entries.push_back({LegendEntry::kSwatch, Math("funnel [γ_L, γ_U]"),
                     WithAlpha(RunColor(runs.empty() ? 0 : runs[0]), 0.35F)});
  const FunnelParams& funnel = scenario.params.funnel;
  entries.push_back({LegendEntry::kNote,
                     Math("ρ_∞ = " + Number(funnel.rho_inf) + ", l = " + Number(funnel.decay)),
                     kInk});
  entries.push_back({LegendEntry::kSwatch, Plain("target"), kTarget});
  // A guided run's legs (issue 19): their targets' dashed outlines and the rings where they
  // switch, in the first such run's colours.
  const auto guided = std::find_if(runs.begin(), runs.end(),
                                   [&](std::size_t k) { return !result.runs[k].legs.empty(); });
  if (guided != runs.end()) {
    entries.push_back({LegendEntry::kLegTarget, Plain("leg targets"), LegTargetColor(*guided)});
    entries.push_back({LegendEntry::kSwitch, Plain("leg switches"), RunColor(*guided)});
  }
  if (!scenario.obstacles.empty()) {
    entries.push_back({LegendEntry::kSwatch, Plain("obstacle"), kObstacle});
  }
  if (map) {
    // The outcomes the map holds, as its cells show them.
    for (const RunStatus status :
         {RunStatus::kSuccess, RunStatus::kFailed, RunStatus::kStopped, RunStatus::kNoPath}) {
      if (std::find(map->cells.begin(), map->cells.end(), status) == map->cells.end()) continue;
      std::string name = ToString(status);
      std::replace(name.begin(), name.end(), '_', ' ');
      entries.push_back({LegendEntry::kSwatch, Plain("map: " + name), *MapCellColor(status)});
    }
  }
  return entries;
}

// Lengths in the legend are in units of a seventh of a capital's height.
constexpr double kSwatchUnits = 16.0;  // the sample line or box before the text

double LegendWidth(const std::vector<LegendEntry>& entries, const Font& font, int em) {
  const double unit = font.CapHeight(em) / 7.0;
  double width = 0;
  for (const auto& entry : entries) {
    const double before = entry.kind == LegendEntry::kTitle ? 0.0 : (kSwatchUnits + 3.0) * unit;
    width = std::max(width, before + font.Width(entry.text, em));
  }
  return width + 12.0 * unit;  // 2 units before the column, 10 after it
}

}  // namespace

double LegendWidthFor(const Scenario& scenario, const SynthesisResult& result,
                      const std::vector<std::size_t>& runs, const SnapshotOptions& options) {
  const Sizes m = SizesFor(options.width, options.height);
  const double width = LegendWidth(LegendEntries(scenario, result, runs, options.map), SnapshotFont(), m.em);
  if (width > 0.4 * options.width) return 0.0;
  return width;
}

void DrawLegend(const Scenario& scenario, const SynthesisResult& result,
                const std::vector<std::size_t>& runs, const SnapshotOptions& options, double width,
                const Pen& pen, SceneGeometry* geometry) {
  if (width <= 0) return;
  const Sizes& sizes = pen.sizes();
  const auto entries = LegendEntries(scenario, result, runs, options.map);
  const double g = pen.TextHeight() / 7.0;
  const double x0 = options.width - width + 2.0 * g;
  double y = 0.5 * sizes.margin;
  const double row = 2.0 * pen.TextHeight();
  const double swatch = kSwatchUnits * g;
  for (const auto& entry : entries) {
    const double text_x = entry.kind == LegendEntry::kTitle ? x0 : x0 + swatch + 3.0 * g;
    const double cy = y + 0.5 * pen.TextHeight();
    switch (entry.kind) {
      case LegendEntry::kTitle:
      case LegendEntry::kNote: break;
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
      case LegendEntry::kLegTarget: {
        const double h = 0.45 * pen.TextHeight();
        const std::vector<Vector3d> box = {{x0, cy - h, 0}, {x0 + swatch, cy - h, 0},
                                           {x0 + swatch, cy + h, 0}, {x0, cy + h, 0},
                                           {x0, cy - h, 0}};
        for (const auto& dash : Pen::Dashes(box, 2.5 * sizes.line, 1.8 * sizes.line)) {
          pen.Ribbon(&geometry->overlay, dash, sizes.thin, entry.color, 0);
        }
        break;
      }
      case LegendEntry::kSwitch:
        pen.Ribbon(&geometry->overlay, {{x0, cy, 0}, {x0 + swatch, cy, 0}}, sizes.line,
                   entry.color, 0);
        pen.FlatRing(&geometry->overlay, x0 + 0.5 * swatch, cy, kSwitchRadius * sizes.line,
                     entry.color);
        break;
    }
    pen.Text(&geometry->text, text_x, y, entry.text, kInk);
    y += row;
  }
}

}  // namespace funnelras::render::internal

#pragma once
// `funnelras snapshot SCENARIO.json [--result RESULT.json] [--map MAP.json] -o OUT.png
// [view flags]`: the funnel tube (x_i, x_j, t) drawn to PNG without a display, over the map. In a build without the renderer
// the subcommand only says so (exit status 3).

#include <CLI/CLI.hpp>
#include <iosfwd>
#include <optional>
#include <string>

#ifdef FUNNELRAS_HAVE_RENDER
#include "funnelras/render.h"
#endif

namespace funnelras::cli {

struct SnapshotArgs {
  std::string scenario_path;               // "-" reads standard input
  std::optional<std::string> result_path;  // drawn as is; absent: synthesize first
  std::optional<std::string> map_path;     // a where-it-works map drawn under the arena
  std::string output_path;                 // "-" writes the PNG to standard output
#ifdef FUNNELRAS_HAVE_RENDER
  render::SnapshotOptions options;
  render::GlBackend backend = render::GlBackend::kAuto;
#endif
  bool quiet = false;
};

/// Declares the subcommand and its flags on `app`; parsing fills `*args`. Range checks
/// (sizes, components, run) are the renderer's, in RunSnapshot.
CLI::App& AddSnapshotCommand(CLI::App& app, SnapshotArgs* args);

/// Reads the scenario (and the result, or synthesizes; and the map), renders and writes the
/// PNG. Exit status: 0 written (failed runs are drawn as failed), 2 unusable input or options
/// (a map of another arena or components), 3 not built, 4 no GL context, no font or drawing
/// failed.
int RunSnapshot(const SnapshotArgs& args, std::ostream& out, std::ostream& err);

}  // namespace funnelras::cli

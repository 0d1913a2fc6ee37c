#pragma once
// `funnelras map SCENARIO.json --grid N [--components i,j] [--threads T] [--shard K/N]
// [--cell-budget-ms N] [-o MAP.json] [--quiet]`: the "where it works" map (map_sweep.h) in
// the format funnel-ras-map/1 (map_json.h).

#include <CLI/CLI.hpp>
#include <iosfwd>
#include <optional>
#include <string>

namespace funnelras::cli {

struct MapArgs {
  std::string scenario_path;  // "-" reads standard input
  std::optional<std::string> output_path;  // standard output when absent
  int grid = 0;
  std::string components = "0,1";  // indices into the constrained components
  int threads = 0;                 // 0: every core (std::thread::hardware_concurrency)
  std::string shard = "0/1";       // K/N, K from 0
  int cell_budget_ms = 250;
  bool quiet = false;
};

CLI::App& AddMapCommand(CLI::App& app, MapArgs* args);

/// Sweeps the grid and writes the map; progress goes to `err` (a bar when it is a terminal).
/// SIGINT stops it: the cells done are kept, the others written not_attempted. Exit status:
/// 0 every cell attempted, 1 interrupted before the end, 2 unusable input.
int RunMap(const MapArgs& args, std::ostream& out, std::ostream& err);

}  // namespace funnelras::cli

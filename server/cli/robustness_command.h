#pragma once
// `funnelras robustness SCENARIO.json [--result R.json] --runs N [--seed S] [--disturbance D]
// [--noise SIGMA] [--noise-hold H] [--gain-error E] [--start-error R] [--threads T]
// [--shard K/N] [--to-horizon] [-o OUT.json] [--quiet]`, and `--replay SEED [--start I]`: the robustness
// study (robustness_study.h) in the format funnel-ras-robustness/1 (robustness_json.h).

#include <CLI/CLI.hpp>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>

namespace funnelras::cli {

struct RobustnessArgs {
  std::string scenario_path;               // "-" reads standard input
  std::optional<std::string> result_path;  // the controllers; synthesized when absent
  std::optional<std::string> output_path;  // standard output when absent
  int runs = 0;                            // per start; required unless replaying
  std::uint64_t seed = 1;
  double disturbance = 0.0;
  double noise = 0.0;
  double noise_hold = 0.02;
  double gain_error = 0.0;
  double start_error = 0.0;
  int threads = 0;            // 0: every core
  std::string shard = "0/1";  // K/N, K from 0
  std::optional<std::uint64_t> replay;  // one run's seed (a summary's worst.seed)
  int start = 0;                        // the start a replay runs from
  bool to_horizon = false;  // never end a run early on its certification
  bool quiet = false;
};

CLI::App& AddRobustnessCommand(CLI::App& app, RobustnessArgs* args);

/// Runs the study (or the one replayed run) and writes it; progress goes to `err`. SIGINT
/// stops it: the runs done are kept, the others written not_attempted. Exit status: 0
/// written, 1 interrupted or no start has a controller, 2 bad arguments or unusable input.
int RunRobustness(const RobustnessArgs& args, std::ostream& out, std::ostream& err);

}  // namespace funnelras::cli

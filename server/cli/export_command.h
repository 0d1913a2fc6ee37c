#pragma once
// `funnelras export SCENARIO.json [--result RESULT.json] [--run K] --lang c -o controller.h
// [--prefix P]`: one run's controller as a dependency-free C99 header.

#include <CLI/CLI.hpp>
#include <iosfwd>
#include <optional>
#include <string>

namespace funnelras::cli {

struct ExportArgs {
  std::string scenario_path;               // "-" reads standard input
  std::optional<std::string> result_path;  // its runs' circumvents; absent: synthesize first
  std::optional<int> run;                  // absent: the first run that succeeded
  std::string lang = "c";
  std::string output_path;                 // "-" writes standard output
  std::string prefix = "funnelras_";
  bool quiet = false;
};

/// Declares the subcommand and its flags on `app`; parsing fills `*args`.
CLI::App& AddExportCommand(CLI::App& app, ExportArgs* args);

/// Reads the scenario (and the result, or synthesizes), writes the header. Exit status: 0
/// written, 1 the chosen run (or every run) did not succeed, 2 unusable input or flags.
int RunExport(const ExportArgs& args, std::ostream& out, std::ostream& err);

}  // namespace funnelras::cli

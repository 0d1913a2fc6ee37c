#pragma once
// `funnelras synthesize SCENARIO.json [-o RESULT.json] [--max-samples N] [--budget-ms N]
// [--run-budget-ms N] [--threads N] [--quiet]`.

#include <CLI/CLI.hpp>
#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>

namespace funnelras::cli {

struct SynthesizeArgs {
  std::string scenario_path;               // "-" reads standard input
  std::optional<std::string> output_path;  // standard output when absent
  std::size_t max_samples = 2000;
  std::optional<int> budget_ms;      // the whole synthesis, shared among the starts
  std::optional<int> run_budget_ms;  // each start's own
  std::optional<int> threads;        // the starts side by side; the machine's cores by default
  bool quiet = false;
};

/// Declares the subcommand and its flags on `app`; parsing fills `*args`.
CLI::App& AddSynthesizeCommand(CLI::App& app, SynthesizeArgs* args);

/// Reads, decodes, synthesizes and writes the result; messages go to `err`, the result to
/// `out` unless an output path is given. Exit status: 0 every run succeeded, 1 some run failed
/// or was rejected, 2 unusable input.
int RunSynthesize(const SynthesizeArgs& args, std::ostream& out, std::ostream& err);

}  // namespace funnelras::cli

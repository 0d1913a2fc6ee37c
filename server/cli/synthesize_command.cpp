#include "synthesize_command.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <ostream>
#include <thread>

#include "exit_codes.h"
#include "funnelras/codec.h"
#include "funnelras/error.h"
#include "funnelras/synthesize.h"
#include "input.h"
#include "output.h"
#include "run_summary.h"
#include "validators.h"

namespace funnelras::cli {

CLI::App& AddSynthesizeCommand(CLI::App& app, SynthesizeArgs* args) {
  CLI::App& command = *app.add_subcommand(
      "synthesize",
      "Run Algorithm 1 for every start of a scenario.");
  command.add_option("SCENARIO", args->scenario_path,
                     "the scenario (funnel-ras/1); - reads standard input")
      ->type_name("FILE")
      ->required();
  command.add_option("-o,--output", args->output_path, "write the result here")
      ->type_name("RESULT.json");
  command.add_option("--max-samples", args->max_samples, "samples kept per trajectory, at least 3")
      ->type_name("N")
      ->check(WholeNumber(3, std::numeric_limits<int>::max()))
      ->capture_default_str();
  command
      .add_option("--budget-ms", args->budget_ms,
                  "stop after N ms of wall-clock time, shared among the starts: each gets an "
                  "equal share of what is left at its turn")
      ->type_name("N")
      ->check(WholeNumber(1, std::numeric_limits<int>::max()));
  command
      .add_option("--run-budget-ms", args->run_budget_ms,
                  "stop any one start after N ms; the later starts still run")
      ->type_name("N")
      ->check(WholeNumber(1, std::numeric_limits<int>::max()));
  command
      .add_option("--threads", args->threads,
                  "run the starts side by side on N threads (default: the machine's cores); "
                  "each run is the same whatever N")
      ->type_name("N")
      ->check(WholeNumber(1, 1024));
  command.add_flag("-q,--quiet", args->quiet, "no summary on standard error");
  command.footer(
      "The result (funnel-ras-result/1) goes to RESULT.json or standard output, one summary\n"
      "line per run to standard error as each run ends. A run stopped by a budget is partial\n"
      "(status failed, stopped true); starts left when --budget-ms runs out are not_attempted.\n"
      "Exit status: 0 every run succeeded, 1 some run failed or was rejected, 2 unusable input.\n");
  return command;
}

int RunSynthesize(const SynthesizeArgs& args, std::ostream& out, std::ostream& err) {
  const std::optional<Problem> read = ReadProblem(args.scenario_path, err);
  if (!read) return kExitUsage;
  const Problem& problem = *read;
  const Scenario& scenario = problem.scenario();
  SynthesisOptions synthesis;
  StopCondition stop;
  if (args.budget_ms) {
    stop = StopCondition::After(std::chrono::milliseconds(*args.budget_ms));
    synthesis.share_time = true;
  }
  if (args.run_budget_ms) synthesis.run_budget = std::chrono::milliseconds(*args.run_budget_ms);
  synthesis.threads = args.threads ? static_cast<std::size_t>(*args.threads)
                                   : std::max(1u, std::thread::hardware_concurrency());
  if (!args.quiet) {
    synthesis.on_run = [&err](std::size_t k, const RunResult& run) {
      err << RunSummary(k, run) << "\n";
      err.flush();
    };
  }
  const SynthesisResult result = Synthesize(problem, synthesis, stop);

  codec::ResultJsonOptions options;
  options.max_samples = args.max_samples;
  // Strings from the engine are meant to be UTF-8; the writer replaces what is not.
  const std::string body = codec::WriteResultJson(scenario, result, options, /*indent=*/2) + "\n";
  if (!WriteOutput(args.output_path, body, out, err)) return kExitUsage;

  bool all_succeeded = true;
  for (const RunResult& run : result.runs) {
    if (run.status != RunStatus::kSuccess) all_succeeded = false;
  }
  if (!args.quiet) {
    for (const auto& warning : result.warnings) err << "warning: " << warning << "\n";
  }
  return all_succeeded ? kExitOk : kExitRunFailed;
}

}  // namespace funnelras::cli

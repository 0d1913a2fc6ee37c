#include "robustness_command.h"

#include <algorithm>
#include <iostream>
#include <limits>
#include <ostream>
#include <thread>

#include "exit_codes.h"
#include "funnelras/codec.h"
#include "funnelras/robustness_json.h"
#include "funnelras/robustness_study.h"
#include "funnelras/synthesize.h"
#include "input.h"
#include "interrupt.h"
#include "output.h"
#include "progress.h"
#include "shard.h"
#include "validators.h"

namespace funnelras::cli {

using sweep::StartsFromResult;
using sweep::ReplayAndWrite;
using sweep::RunAndWriteStudy;
using sweep::StartsFromSynthesis;
using sweep::StudyOptions;
using sweep::StudyStart;

namespace {

constexpr const char* kSpeaker = "funnelras robustness: ";

// The controllers: read from --result, or synthesized once. Nothing after saying why on `err`.
std::optional<std::vector<StudyStart>> Controllers(const RobustnessArgs& args,
                                                   const Problem& problem, std::ostream& err) {
  if (!args.result_path) {
    return StartsFromSynthesis(problem, Synthesize(problem));
  }
  std::string error;
  const std::optional<std::string> text = ReadAll(*args.result_path, &error);
  if (!text) {
    err << kSpeaker << "--result: " << error << "\n";
    return std::nullopt;
  }
  try {
    return StartsFromResult(problem, codec::ParseJson(*text));
  } catch (const ScenarioError& e) {
    PrintErrors(err, SourceName(*args.result_path), e.errors());
    return std::nullopt;
  }
}

}  // namespace

CLI::App& AddRobustnessCommand(CLI::App& app, RobustnessArgs* args) {
  CLI::App& command = *app.add_subcommand(
      "robustness",
      "Simulate each start's synthesized controller N times under seeded perturbations.");
  command.add_option("SCENARIO", args->scenario_path,
                     "the scenario (funnel-ras/1); - reads standard input")
      ->type_name("FILE")
      ->required();
  command.add_option("--result", args->result_path,
                     "the controllers (funnel-ras-result/1 of this scenario); default: "
                     "synthesize once")
      ->type_name("R.json");
  command.add_option("--runs", args->runs, "N perturbed runs per start")
      ->type_name("N")
      ->check(WholeNumber(1, 100000000));
  command.add_option("--seed", args->seed, "the study's seed; run r of start s draws from "
                                           "splitmix64 of (seed, s, r)")
      ->type_name("S")
      ->capture_default_str();
  command.add_option("--disturbance", args->disturbance,
                     "D: a smooth random disturbance |d_i(t)| <= D on every state component")
      ->type_name("D")
      ->check(NonNegativeNumber())
      ->capture_default_str();
  command.add_option("--noise", args->noise,
                     "SIGMA: Gaussian measurement noise of standard deviation SIGMA, held over "
                     "--noise-hold")
      ->type_name("SIGMA")
      ->check(NonNegativeNumber())
      ->capture_default_str();
  command.add_option("--noise-hold", args->noise_hold, "H: the noise is redrawn every H s")
      ->type_name("H")
      ->check(PositiveNumber())
      ->capture_default_str();
  command.add_option("--gain-error", args->gain_error,
                     "E: the plant's g is (1 + e) g, e uniform in [-E, E] per run (E < 1)")
      ->type_name("E")
      ->check(NonNegativeNumber(1.0))
      ->capture_default_str();
  command.add_option("--start-error", args->start_error,
                     "R: the start uniform in the box of half-side R around it (constrained "
                     "components)")
      ->type_name("R")
      ->check(NonNegativeNumber())
      ->capture_default_str();
  command.add_option("--threads", args->threads, "worker threads (default: every core)")
      ->type_name("T")
      ->check(WholeNumber(1, 1024));
  command
      .add_option("--shard", args->shard,
                  "compute only the runs i = s * N + r with i mod N == K (K from 0); merge "
                  "joins the shards")
      ->type_name("K/N")
      ->check(ShardSpec())
      ->capture_default_str();
  command.add_option("--replay", args->replay,
                     "run only the run of this seed (a summary's worst.seed), its trajectory "
                     "in the output")
      ->type_name("SEED");
  command.add_option("--start", args->start, "the start a replay runs from (from 0)")
      ->type_name("I")
      ->check(WholeNumber(0, std::numeric_limits<int>::max()))
      ->capture_default_str();
  command.add_flag("--to-horizon", args->to_horizon,
                   "simulate every run to the horizon (default: a run without measurement noise "
                   "ends once certified, as synthesis does)");
  command.add_option("-o,--output", args->output_path, "write the study here")
      ->type_name("OUT.json");
  command.add_flag("-q,--quiet", args->quiet, "no progress on standard error");
  command.footer(
      "The study (funnel-ras-robustness/1) goes to OUT.json or standard output: per start the\n"
      "success rate with its Wilson 95% interval, the reach-time, clearance and input\n"
      "distributions and the worst run (its seed, for --replay), then every run on a line. It is\n"
      "the same whatever --threads. Ctrl-C keeps the runs done and writes the rest\n"
      "not_attempted.\n"
      "Exit status: 0 written, 1 interrupted or no start has a controller, 2 unusable input.\n");
  return command;
}

int RunRobustness(const RobustnessArgs& args, std::ostream& out, std::ostream& err) {
  if (!args.replay && args.runs < 1) {
    err << kSpeaker << "--runs: needs the number of runs per start (or --replay SEED)\n";
    return kExitUsage;
  }
  const std::optional<Problem> read = ReadProblem(args.scenario_path, err);
  if (!read) return kExitUsage;
  const Problem& problem = *read;
  StudyOptions options;
  options.perturbations.disturbance = args.disturbance;
  options.perturbations.noise = args.noise;
  options.perturbations.noise_hold = args.noise_hold;
  options.perturbations.gain_error = args.gain_error;
  options.perturbations.start_error = args.start_error;
  if (std::string why = PerturbationProblem(options.perturbations); !why.empty()) {
    // The engine names the field ("noise_hold: …"), the command line its flag.
    std::replace(why.begin(), why.begin() + static_cast<std::ptrdiff_t>(why.find(':')), '_', '-');
    err << kSpeaker << "--" << why << "\n";
    return kExitUsage;
  }
  options.runs = args.runs;
  options.simulation.stop_when_certified = !args.to_horizon;
  options.seed = args.seed;
  options.shard = *ParseShard(args.shard);
  options.threads = args.threads > 0 ? static_cast<unsigned>(args.threads)
                                     : std::max(1u, std::thread::hardware_concurrency());
  const std::size_t count = problem.scenario().starts.size();
  if (args.replay && static_cast<std::size_t>(args.start) >= count) {
    err << kSpeaker << "--start: the scenario has " << count << " start(s), numbered from 0, got "
        << args.start << "\n";
    return kExitUsage;
  }
  const std::optional<std::vector<StudyStart>> starts = Controllers(args, problem, err);
  if (!starts) return kExitUsage;
  const std::string source = args.result_path ? "result" : "synthesized";

  if (args.replay) {
    const StudyStart& start = (*starts)[static_cast<std::size_t>(args.start)];
    if (!start.tested) {
      err << kSpeaker << "--start: start " << args.start << " cannot be replayed: " << start.reason
          << "\n";
      return kExitUsage;
    }
    return WriteOutput(args.output_path,
                       ReplayAndWrite(problem, start, static_cast<std::size_t>(args.start),
                                      *args.replay, options, source),
                       out, err)
               ? kExitOk
               : kExitUsage;
  }

  const InterruptGuard guard;
  options.cancel = &InterruptGuard::interrupted();
  Progress progress(err, "robustness", StandardErrorIsTerminal() && &err == &std::cerr);
  if (!args.quiet) {
    options.on_progress = [&progress](std::size_t done, std::size_t total) {
      progress.Update(done, total);
    };
  }
  bool complete = true;
  const std::string study = RunAndWriteStudy(problem, *starts, options, source, &complete);
  progress.Finish();
  if (!WriteOutput(args.output_path, study, out, err)) return kExitUsage;
  if (!complete) {
    err << kSpeaker << "interrupted; the runs not done are not_attempted\n";
    return kExitRunFailed;
  }
  if (std::none_of(starts->begin(), starts->end(), [](const StudyStart& s) { return s.tested; })) {
    err << kSpeaker << "no start has a controller to perturb (no run succeeded)\n";
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace funnelras::cli

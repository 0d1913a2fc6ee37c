#include "export_command.h"

#include <cerrno>
#include <fstream>
#include <ostream>
#include <string>
#include <system_error>

#include "exit_codes.h"
#include "funnelras/codec.h"
#include "funnelras/error.h"
#include "funnelras/export.h"
#include "funnelras/synthesize.h"
#include "input.h"
#include "run_summary.h"
#include "validators.h"

namespace funnelras::cli {
namespace {

// "2 circumvent(s)", or for a chain of legs the count in all and per leg that has any:
// "18 legs, 3 circumvent(s) in all (leg 4: 2, leg 9: 1)".
std::string CircumventCount(const exporter::ExportRun& run) {
  if (run.legs.empty()) return std::to_string(run.circumvents.size()) + " circumvent(s)";
  std::size_t all = 0;
  std::string each;
  for (std::size_t k = 0; k < run.legs.size(); ++k) {
    const std::size_t count = run.legs[k].circumvents.size();
    all += count;
    if (count > 0) {
      each += std::string(each.empty() ? " (" : ", ") + "leg " + std::to_string(k) + ": " +
              std::to_string(count);
    }
  }
  return std::to_string(run.legs.size()) + " legs, " + std::to_string(all) +
         " circumvent(s) in all" + (each.empty() ? "" : each + ")");
}

}  // namespace

CLI::App& AddExportCommand(CLI::App& app, ExportArgs* args) {
  CLI::App& command = *app.add_subcommand(
      "export", "Write one run's controller as a dependency-free C99 header.");
  command.add_option("SCENARIO", args->scenario_path,
                     "the scenario (funnel-ras/1); - reads standard input")
      ->type_name("FILE")
      ->required();
  command.add_option("-o,--output", args->output_path, "the header; - writes standard output")
      ->type_name("OUT.h")
      ->required();
  command.add_option("--result", args->result_path,
                     "export a run of this result instead of synthesizing")
      ->type_name("RESULT.json");
  command.add_option("--run", args->run, "the run to export (default: the first that succeeded)")
      ->type_name("K")
      ->check(WholeNumber(0, 1 << 20));
  command.add_option("--lang", args->lang, "the language of the controller")
      ->type_name("c")
      ->check(CLI::IsMember({"c"}))
      ->capture_default_str();
  command.add_option("--prefix", args->prefix,
                     "prefix of every symbol (macros in upper case), a C identifier")
      ->type_name("P")
      ->check(CLI::Validator(
          [](std::string& text) { return exporter::PrefixProblem(text); }, ""))
      ->capture_default_str();
  command.add_flag("-q,--quiet", args->quiet, "no summary on standard error");
  command.footer(
      "Only a run that succeeded (verified by the engine) is exported; a failed, rejected or\n"
      "stopped run is refused with its reason. The header needs only <math.h>; README.md,\n"
      "\"Exporting a controller\", documents its API and accuracy.\n"
      "Exit status: 0 written, 1 the chosen run (or every run) did not succeed,\n"
      "2 unusable input or flags.\n");
  return command;
}

int RunExport(const ExportArgs& args, std::ostream& out, std::ostream& err) {
  const std::optional<Problem> read = ReadProblem(args.scenario_path, err);
  if (!read) return kExitUsage;
  const Problem& problem = *read;
  // A result has one run per start: the index is checked once, before any work, so every
  // refusal ChooseRun makes at --run afterwards is of a run that did not succeed (exit 1).
  const std::string bad_index =
      exporter::RunIndexProblem(args.run, problem.scenario().starts.size());
  if (!bad_index.empty()) {
    err << "funnelras export: --run: " << bad_index << "\n";
    return kExitUsage;
  }
  exporter::ExportRun run;
  if (args.result_path) {
    std::string error;
    const auto text = ReadAll(*args.result_path, &error);
    if (!text) {
      err << "funnelras: " << error << "\n";
      return kExitUsage;
    }
    try {
      run = exporter::ChooseRun(codec::ParseJson(*text), problem, args.run, "", "--run");
    } catch (const ScenarioError& e) {
      // A run that did not succeed is an outcome (1); a bad document is 2.
      if (e.errors().size() == 1 && e.errors().front().pointer == "--run") {
        err << "funnelras export: " << e.errors().front().message << "\n";
        return kExitRunFailed;
      }
      PrintErrors(err, SourceName(*args.result_path), e.errors());
      return kExitUsage;
    }
  } else {
    const SynthesisResult result = Synthesize(problem);
    if (!args.quiet) {
      for (std::size_t k = 0; k < result.runs.size(); ++k) err << RunSummary(k, result.runs[k]) << "\n";
    }
    try {
      run = exporter::ChooseRun(result, args.run, "--run");
    } catch (const ScenarioError& e) {
      err << "funnelras export: " << e.errors().front().message << "\n";
      return kExitRunFailed;
    }
  }
  exporter::ExportOptions options;
  options.prefix = args.prefix;
  options.source = SourceName(args.scenario_path);
  const std::string header = exporter::ExportC(problem, run, options);
  if (args.output_path == "-") {
    out << header;
    out.flush();
  } else {
    std::ofstream file(args.output_path, std::ios::binary | std::ios::trunc);
    file << header;
    file.close();
    if (!file) {
      err << "funnelras: cannot write " << args.output_path << ": "
          << std::generic_category().message(errno) << "\n";
      return kExitUsage;
    }
  }
  if (!args.quiet) {
    err << "export: run " << run.index << ", " << CircumventCount(run) << ", " << header.size()
        << " bytes"
        << (args.output_path == "-" ? "" : ", written to " + args.output_path) << "\n";
  }
  return kExitOk;
}

}  // namespace funnelras::cli

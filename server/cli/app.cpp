#include "app.h"

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>

#include "exit_codes.h"
#include "export_command.h"
#include "funnelras/version.h"
#include "map_command.h"
#include "merge_command.h"
#include "robustness_command.h"
#include "serve_command.h"
#include "serve_program.h"
#include "snapshot_command.h"
#include "synthesize_command.h"

namespace funnelras::cli {
namespace {

// "funnelras" or "funnelras serve": who speaks in a message.
std::string Speaker(const CLI::App& app) {
  const auto chosen = app.get_subcommands();
  return chosen.empty() ? app.get_name() : app.get_name() + " " + chosen.front()->get_name();
}

std::string Failure(const CLI::App& app, const std::string& what) {
  return Speaker(app) + ": " + what + "\n(see " + Speaker(app) + " --help)\n";
}

// Words no option or positional took, in our words: CLI11's "The following argument was
// not expected" does not say whether it took the word for a flag or a command.
std::string Unexpected(const CLI::App& app) {
  const CLI::App* chosen = app.get_subcommands().empty() ? nullptr : app.get_subcommands().front();
  for (const CLI::App* level : {&app, chosen}) {
    if (level == nullptr || level->get_prefix_command() || level->remaining().empty()) continue;
    const std::string word = level->remaining().front();
    if (word.size() > 1 && word[0] == '-') return "unknown flag \"" + word + "\"";
    if (level == &app) return "unknown command \"" + word + "\"";
    return "unexpected argument \"" + word + "\"";
  }
  return "";
}

int Run(int argc, const char* const* argv, ServeRunner run_serve) {
  CLI::App app("Funnel-based control for reach-avoid-stay specifications.", "funnelras");
  app.set_version_flag("--version", std::string("funnelras ") + kVersion,
                       "print the version and exit");
  // Unknown words are reported by Unexpected(), naming what they were taken for.
  app.allow_extras();
  app.failure_message([](const CLI::App* top, const CLI::Error& e) {
    return Failure(*top, e.what());
  });
  CLI::App& help = *app.add_subcommand("help", "print this help and exit");
  SynthesizeArgs synthesize;
  ServeArgs serve;
  SnapshotArgs snapshot;
  ExportArgs export_args;
  MapArgs map;
  MergeArgs merge;
  RobustnessArgs robustness;
  CLI::App& synthesize_command = AddSynthesizeCommand(app, &synthesize);
  CLI::App& serve_command = AddServeCommand(app, &serve);
  CLI::App& snapshot_command = AddSnapshotCommand(app, &snapshot);
  CLI::App& export_command = AddExportCommand(app, &export_args);
  CLI::App& map_command = AddMapCommand(app, &map);
  CLI::App& merge_command = AddMergeCommand(app, &merge);
  CLI::App& robustness_command = AddRobustnessCommand(app, &robustness);
  for (CLI::App* command : {&synthesize_command, &serve_command, &snapshot_command,
                            &export_command, &map_command, &merge_command,
                            &robustness_command}) {
    command->allow_extras(!command->get_prefix_command());
  }
  app.footer(
      "funnelras SUBCOMMAND --help lists the subcommand's flags.\n"
      "Exit status: 0 done; 1 a run failed or was rejected (synthesize, export), the server could not\n"
      "start (serve), interrupted (map, robustness); 2 bad arguments or unusable input; 3 not in\n"
      "this build, or the port is taken (serve); 4 no GL context or drawing failed (snapshot).\n");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are 0 and print to standard output; the rest is a usage error.
    return app.exit(e, std::cout, std::cerr) == 0 ? kExitOk : kExitUsage;
  }
  if (const std::string unexpected = Unexpected(app); !unexpected.empty()) {
    std::cerr << Failure(app, unexpected);
    return kExitUsage;
  }
  if (help) {
    // app.help() would describe the chosen subcommand, `help` itself.
    std::cout << app.get_formatter()->make_help(&app, app.get_name(), CLI::AppFormatMode::Normal);
    return kExitOk;
  }
  if (synthesize_command) return RunSynthesize(synthesize, std::cout, std::cerr);
  if (serve_command) return run_serve ? run_serve(serve) : BecomeServeProgram(argc, argv);
  if (snapshot_command) return RunSnapshot(snapshot, std::cout, std::cerr);
  if (export_command) return RunExport(export_args, std::cout, std::cerr);
  if (map_command) return RunMap(map, std::cout, std::cerr);
  if (merge_command) return RunMerge(merge, std::cout, std::cerr);
  if (robustness_command) return RunRobustness(robustness, std::cout, std::cerr);
  std::cerr << app.help();
  return kExitUsage;
}

}  // namespace

int Main(int argc, const char* const* argv, ServeRunner run_serve) {
  try {
    return Run(argc, argv, run_serve);
  } catch (const std::exception& e) {
    std::cerr << "funnelras: " << e.what() << "\n";
    return kExitUsage;
  } catch (...) {
    std::cerr << "funnelras: unexpected error\n";
    return kExitUsage;
  }
}

}  // namespace funnelras::cli

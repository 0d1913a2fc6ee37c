#pragma once
// The command-line front door: `funnelras synthesize | serve | snapshot`. Everything here is a
// thin layer over the codec and the engine; the parsing is separate from the running so the
// tests can drive both without a process.

#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "funnelras/synthesize.h"
#ifdef FUNNELRAS_HAVE_RENDER
#include "funnelras/render.h"
#endif

namespace funnelras::cli {

/// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;  // synthesis ran, some run failed or was rejected
inline constexpr int kExitUsage = 2;      // bad arguments, unreadable or invalid scenario
inline constexpr int kExitNotBuilt = 3;   // the subcommand is not part of this build
inline constexpr int kExitRenderFailed = 4;  // snapshot: no GL context here, or drawing failed

struct SynthesizeArgs {
  std::string scenario_path;               // "-" reads standard input
  std::optional<std::string> output_path;  // standard output when absent
  std::size_t max_samples = 2000;
  bool quiet = false;
};

/// Parses the arguments after `synthesize`. Returns nothing and sets `*error` on misuse.
std::optional<SynthesizeArgs> ParseSynthesizeArgs(const std::vector<std::string>& args,
                                                  std::string* error);

/// Reads, decodes, synthesizes and writes the result; messages go to `err`, the result to
/// `out` unless an output path is given. Returns one of the exit codes above.
int RunSynthesize(const SynthesizeArgs& args, std::ostream& out, std::ostream& err);

/// One line per run for the terminal, e.g.
/// "run 0: success in 2 iterations, reach 6.4 s, clearance 0.021, max |u| 812".
std::string RunSummary(std::size_t index, const RunResult& run);

#ifdef FUNNELRAS_HAVE_RENDER
struct SnapshotArgs {
  std::string scenario_path;               // "-" reads standard input
  std::optional<std::string> result_path;  // drawn as is; absent: synthesize first
  std::string output_path;                 // "-" writes the PNG to standard output
  render::SnapshotOptions options;
  render::GlBackend backend = render::GlBackend::kAuto;
  bool quiet = false;
};

/// Parses the arguments after `snapshot`. Returns nothing and sets `*error` on misuse. Range
/// checks that need the scenario (components, run) are RunSnapshot's.
std::optional<SnapshotArgs> ParseSnapshotArgs(const std::vector<std::string>& args,
                                              std::string* error);

/// Reads the scenario (and the result, or synthesizes), renders and writes the PNG. Exit
/// status: 0 written (failed runs are drawn as failed), 2 unusable input or options,
/// 4 no GL context or drawing failed.
int RunSnapshot(const SnapshotArgs& args, std::ostream& out, std::ostream& err);
#endif

/// Entry points for main(): argv[0] is the subcommand's name.
int RunSynthesizeCommand(int argc, char** argv);
int RunSnapshotCommand(int argc, char** argv);

void PrintUsage(std::ostream& out);

}  // namespace funnelras::cli

#pragma once
// A deployable controller: one run's closed-form law (the reach funnel, its circumvents, the
// adaptive widening α and the input map u = −gᵀ (g gᵀ)⁻¹ v) written out as one dependency-free
// C99 header (<math.h> only, no allocation, static const data). README.md, "Exporting a
// controller", says how to use it and how accurate it is.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "funnelras/funnel.h"
#include "funnelras/problem.h"
#include "funnelras/run_result.h"

namespace funnelras::exporter {

/// One leg of a guided run (RunResult::legs): its own funnel, taking over at t_begin.
struct ExportLeg {
  Box state_space;
  Box target;
  double rho_inf = 0.0;
  std::vector<Circumvent> circumvents;  // times from the leg's start
  double t_begin = 0.0;
  double t_switch = 0.0;
  Vector start;  // the state at t_begin
};

/// The part of a run a controller is made of.
struct ExportRun {
  int index = 0;  // the run's position in the result (= its start's in the scenario)
  RunStatus status = RunStatus::kFailed;
  std::string reason;
  std::vector<Circumvent> circumvents;
  /// A guided run's legs, in order (empty for a one-funnel run): the header then chains one
  /// funnel per leg.
  std::vector<ExportLeg> legs;
};

struct ExportOptions {
  /// Prefix of every symbol and macro the header defines (macros take it in upper case), so
  /// two controllers can live in one program. A C identifier of at most 32 characters.
  std::string prefix = "funnelras_";
  /// Where the scenario came from, for the header's first comment.
  std::string source;
};

/// Why `prefix` cannot prefix C identifiers, or empty when it can.
std::string PrefixProblem(const std::string& prefix);

/// Why run `k` cannot be one of `runs` runs (numbered from 0), or empty when it can (or
/// when k is not given).
std::string RunIndexProblem(std::optional<int> k, std::size_t runs);

/// The run to export from a synthesis: run `k` if given, else the first success.
/// @throws ScenarioError at pointer `pointer` ("/run" in a request body; the CLI names
/// --run): k out of range, the chosen run not a success (a controller that was not verified
/// is never exported), or no run succeeded.
ExportRun ChooseRun(const SynthesisResult& result, std::optional<int> k,
                    const std::string& pointer = "/run");

/// The same from a result document (funnel-ras-result/1): the runs' status, reason and
/// circumvents (every digit, as the codec writes them), checked against the problem (the
/// component in range, positive radius, finite numbers). `at` prefixes the pointers into the
/// result ("/result" in a request body). @throws ScenarioError.
ExportRun ChooseRun(const nlohmann::json& result, const Problem& problem, std::optional<int> k,
                    const std::string& at = "", const std::string& run_pointer = "/run");

/// The C99 header of `run`'s controller. @pre run.status is kSuccess (ChooseRun's), the
/// prefix passes PrefixProblem. @throws std::invalid_argument otherwise.
std::string ExportC(const Problem& problem, const ExportRun& run, const ExportOptions& options);

/// "controller.h"-style file name for a Content-Disposition: the scenario's name, made safe.
std::string HeaderFileName(const Problem& problem);

}  // namespace funnelras::exporter

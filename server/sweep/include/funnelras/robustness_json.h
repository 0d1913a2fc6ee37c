#pragma once
// The robustness format `funnel-ras-robustness/1` (README.md, "How robust: perturbed runs"): a
// header (scenario, where the controllers came from, the study's settings, the shard a file
// holds), then per start its summary, then the runs one a line in (start, run) order. The
// summaries are computed from the runs' JSON, so a study and the merge of its shards, written
// by the same function from the same runs, are byte-equal.

#include <string>
#include <vector>

#include "funnelras/problem.h"
#include "funnelras/robustness_study.h"
#include "funnelras/sweep_file.h"

namespace funnelras::sweep {


inline constexpr const char* kRobustnessFormat = "funnel-ras-robustness/1";
/// Bins of every histogram in the summaries.
inline constexpr int kHistogramBins = 20;

/// The header: format, scenario (name, digest), controller source ("result" or
/// "synthesized"), the study (runs per start, seed, perturbations and how they are modelled,
/// the integrator's settings), "shard" when the file holds one shard of several.
SweepJson RobustnessHeader(const Problem& problem, const StudyOptions& options,
                           const std::string& source);

/// Per start what does not depend on the runs: index, start, the controller's size or why the
/// start is skipped.
std::vector<SweepJson> StartEntries(const std::vector<StudyStart>& starts);

/// A run as the format writes it (its seed as a decimal string: 64 bits do not fit a
/// JavaScript number).
SweepJson RunToJson(const StudyRun& run);

/// The document: `header`, then "starts" (each entry with its "summary" from the runs of that
/// start), then "runs" one a line. @pre header holds neither key; runs in (start, run) order.
std::string WriteRobustnessJson(SweepJson header, std::vector<SweepJson> starts,
                                const std::vector<SweepJson>& runs);

/// A replay (--replay): the header, "replay" (the run) and its samples one a line under
/// "trajectory". @pre run.result.trajectory is kept.
std::string WriteReplayJson(SweepJson header, const StudyRun& run);

/// The study run (RunStudy) and written (RobustnessHeader, StartEntries, the runs) as one
/// document; `*complete` (when given) says whether every run the shard owns was attempted.
std::string RunAndWriteStudy(const Problem& problem, const std::vector<StudyStart>& starts,
                             const StudyOptions& options, const std::string& source,
                             bool* complete = nullptr);

/// One run replayed from its seed (ReplayRun) and written (WriteReplayJson), the header
/// without the runs per start. @pre start.tested.
std::string ReplayAndWrite(const Problem& problem, const StudyStart& start,
                           std::size_t start_index, std::uint64_t seed, StudyOptions options,
                           const std::string& source);

}  // namespace funnelras::sweep

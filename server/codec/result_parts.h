#pragma once
// What the two encoders of a result share (private to the codec): which samples each run
// writes, the response cap, and the small parts of a run written as nlohmann trees.
// ResultToJson (result_encode.cpp) builds the whole document as a tree; WriteResultJson
// (result_write.cpp) writes its text straight from the result, the samples without a tree.

#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "funnelras/codec.h"

namespace funnelras::codec::internal {

/// Trajectory and funnel samples are for display: kSampleDigits significant digits are plenty
/// (kTimeDigits for times), and the shortest round-trip form of a rounded double is short, which
/// halves the size and the time to write a result. The circumvents and metrics keep every digit.
inline constexpr int kSampleDigits = 7;
inline constexpr int kTimeDigits = 9;
double Rounded(double value, int digits);

/// A value rounded to some significant digits: mantissa × 10^−power, or the value itself where
/// it is not rounded (zero, or beyond 10^±25).
struct RoundedDecimal {
  double original;
  std::int64_t mantissa;
  double scale;  // 10^power
  int power;
  bool rounded;

  double value() const { return rounded ? static_cast<double>(mantissa) / scale : original; }
  /// Whether mantissa × 10^−power is value()'s shortest form: 10^power is exact up to 10^22, so
  /// value() is that decimal correctly rounded, and a decimal of at most 15 digits is the
  /// shortest form of the double nearest to it.
  bool exact() const { return rounded && power >= 0 && power <= 22; }
};

/// 10^(i − 32) for i in [0, 64): the scales rounding multiplies by.
extern const std::array<double, 64> kPowers;

/// ⌊log₁₀ |value|⌋ as kPowers draws the line (|value| ≥ 10^e), for a finite non-zero
/// magnitude: from the binary exponent, which leaves two candidates, and one comparison
/// (std::log10 and std::floor took a third of the time of writing a result).
inline int DecimalExponent(double magnitude) {
  const auto bits = std::bit_cast<std::uint64_t>(magnitude);
  const int binary = static_cast<int>((bits >> 52) & 0x7ff) - 1023;
  // 2^binary ≤ |value| < 2^(binary+1), so ⌊binary · log₁₀ 2⌋ is e or e − 1.
  const double product = binary * 0.30102999566398120;
  int estimate = static_cast<int>(product);  // toward zero; std::floor is a call without SSE4.1
  if (product < estimate) --estimate;
  if (binary == -1023 || estimate + 1 < -32 || estimate + 1 >= 32) {
    return static_cast<int>(std::floor(std::log10(magnitude)));  // subnormal or off the table
  }
  return magnitude >= kPowers[static_cast<std::size_t>(estimate + 1 + 32)] ? estimate + 1
                                                                           : estimate;
}

/// `value` rounded to `digits` significant digits. Inline: it runs for every sample written.
inline RoundedDecimal RoundToDigits(double value, int digits) {
  if (value == 0.0 || !std::isfinite(value)) return {value, 0, 1.0, 0, false};
  const int index = digits - 1 - DecimalExponent(std::abs(value)) + 32;
  if (index < 0 || index >= 64) return {value, 0, 1.0, 0, false};
  const double scale = kPowers[static_cast<std::size_t>(index)];
  // std::round, half away from zero, without its call: |x| < 10^digits, far inside an int64,
  // and adding the largest double below ½ before truncating rounds every double right.
  const double x = value * scale;
  const auto mantissa = static_cast<std::int64_t>(x + std::copysign(0.49999999999999994, x));
  return {value, mantissa, scale, index - 32, true};
}

/// The kept samples' times and rows as trees (Finite-checked, rounded), naming `what` in the
/// error for a non-finite one.
nlohmann::json EncodeTimes(const std::vector<double>& t, const std::vector<std::size_t>& keep);
nlohmann::json EncodeSamples(const std::vector<Vector>& samples,
                             const std::vector<std::size_t>& keep, const char* what);

/// What the thinning of one scenario's trajectories needs.
struct Publishing {
  std::vector<int> constrained;  // empty: the model could not be built; buckets only
  double tolerance = 0.0;        // absolute, in state units
};

/// The samples of one trajectory that are written, and the drawn path's bound when known.
struct Published {
  std::vector<std::size_t> keep;
  std::optional<double> deviation;
};

/// Everything about a result's document that is decided before any of it is written.
struct ResultPlan {
  Publishing publishing;
  std::vector<Published> runs;  // per run of the result
  /// The numbers the runs' trajectories and funnels would hold without the response cap.
  std::size_t numbers = 0;
  /// When the response cap binds: the samples every run is thinned to, the "thinned" object
  /// and the warning that say so.
  std::optional<std::size_t> capped_samples;
  std::optional<nlohmann::json> thinned;
  std::optional<std::string> thinned_warning;
};

/// What the thinning of `scenario`'s trajectories needs under `options`.
Publishing PublishingFor(const Scenario& scenario, const ResultJsonOptions& options);

/// Checks every run's sample counts and picks the samples to write under options' limits.
/// @throws std::logic_error for sample counts that disagree.
ResultPlan PlanResult(const Scenario& scenario, const SynthesisResult& result,
                      const ResultJsonOptions& options);
/// PlanResult over some runs only, the cap (options.max_numbers) theirs alone: what a
/// streamed answer plans for each run as it comes.
ResultPlan PlanRuns(const Publishing& publishing, std::span<const RunResult> runs,
                    const ResultJsonOptions& options);
/// Sets plan.thinned and plan.thinned_warning for a cap of `samples` a run over `numbers`.
void NoteThinned(ResultPlan& plan, std::size_t samples, std::size_t numbers,
                 const ResultJsonOptions& options);

/// A run's status as the format writes it (a stopped run is failed, and says it was stopped).
const char* StatusName(const RunResult& run);
/// The run's "stopped": cut short, or never attempted, by the stop condition.
bool WasStopped(const RunResult& run);

// The small parts of a run, as the format writes them; each @throws std::logic_error for a
// non-finite number.
nlohmann::json EncodeCircumvents(const std::vector<Circumvent>& circumvents);
nlohmann::json EncodeMetrics(const Metrics& metrics);
nlohmann::json EncodeInputLimit(const InputLimitReport& report);
/// A `guided` run's legs: each its state space, target, ρ∞, start state (from `trajectory`, the
/// run's), circumvents and times.
nlohmann::json EncodeLegs(const std::vector<Leg>& legs, const Trajectory& trajectory);
nlohmann::json EncodeLog(const std::vector<IterationRecord>& log, const ResultJsonOptions& options,
                         const Publishing& publishing);

}  // namespace funnelras::codec::internal

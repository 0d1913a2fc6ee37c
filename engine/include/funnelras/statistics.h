#pragma once
// Summaries of a Monte Carlo study: a binomial proportion's confidence interval, quantiles and
// a histogram of a sample.

#include <cstddef>
#include <vector>

namespace funnelras {

/// z such that P(|Z| <= z) = 0.95 for a standard normal Z (the 0.975 quantile).
inline constexpr double kZ95 = 1.959963984540054;

struct Interval {
  double lower = 0.0;
  double upper = 0.0;
};

/// The Wilson score interval (Wilson 1927) for `successes` of `trials` at 95%: with p̂ = s/n,
///   centre = (p̂ + z²/(2n)) / (1 + z²/n),
///   half   = z / (1 + z²/n) · √(p̂(1 − p̂)/n + z²/(4n²)),
/// [centre − half, centre + half], clamped to [0, 1]. Unlike p̂ ± z√(p̂(1−p̂)/n) it is never
/// empty at p̂ = 0 or 1 and keeps its coverage for small n. [0, 1] for n = 0.
/// @pre successes <= trials.
Interval Wilson95(std::size_t successes, std::size_t trials);

/// The q-quantile of `sorted` (ascending, not empty) by linear interpolation between order
/// statistics (Hyndman and Fan's type 7, R's default, Python's statistics.quantiles
/// method="inclusive"): h = (n − 1) q, x[⌊h⌋] + (h − ⌊h⌋)(x[⌊h⌋+1] − x[⌊h⌋]).
/// @pre 0 <= q <= 1.
double Quantile(const std::vector<double>& sorted, double q);

/// `bins` equal bins from the smallest to the largest value of `sorted` (ascending, not empty);
/// a value v falls in bin ⌊(v − lo) / w⌋, the largest in the last bin (closed on the right).
/// All values equal: one bin [v, v] holding them all.
struct Histogram {
  std::vector<double> edges;  // bins + 1, ascending
  std::vector<std::size_t> counts;
};
Histogram MakeHistogram(const std::vector<double>& sorted, int bins);

}  // namespace funnelras

#include "funnelras/statistics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace funnelras {

Interval Wilson95(std::size_t successes, std::size_t trials) {
  if (successes > trials) throw std::invalid_argument("Wilson95: more successes than trials");
  if (trials == 0) return {0.0, 1.0};
  const double n = static_cast<double>(trials);
  const double p = static_cast<double>(successes) / n;
  const double z2 = kZ95 * kZ95;
  const double scale = 1.0 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / scale;
  const double half = kZ95 / scale * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double Quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty() || !(q >= 0.0 && q <= 1.0)) {
    throw std::invalid_argument("Quantile: needs values and 0 <= q <= 1");
  }
  const double h = static_cast<double>(sorted.size() - 1) * q;
  const auto below = static_cast<std::size_t>(std::floor(h));
  if (below + 1 >= sorted.size()) return sorted.back();
  return sorted[below] + (h - static_cast<double>(below)) * (sorted[below + 1] - sorted[below]);
}

Histogram MakeHistogram(const std::vector<double>& sorted, int bins) {
  if (sorted.empty() || bins < 1) throw std::invalid_argument("MakeHistogram: needs values and bins");
  Histogram histogram;
  const double lo = sorted.front();
  const double hi = sorted.back();
  if (!(hi > lo)) {
    histogram.edges = {lo, hi};
    histogram.counts = {sorted.size()};
    return histogram;
  }
  const double width = (hi - lo) / bins;
  for (int k = 0; k <= bins; ++k) histogram.edges.push_back(k == bins ? hi : lo + k * width);
  histogram.counts.assign(static_cast<std::size_t>(bins), 0);
  for (const double v : sorted) {
    const auto bin = std::min(static_cast<std::size_t>((v - lo) / width),
                              static_cast<std::size_t>(bins - 1));
    ++histogram.counts[bin];
  }
  return histogram;
}

}  // namespace funnelras

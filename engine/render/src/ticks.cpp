#include "ticks.h"

#include <cmath>
#include <cstdio>

namespace funnelras::render::internal {

double NiceStep(double range, int count) {
  if (!(range > 0.0) || !std::isfinite(range)) return 1.0;
  const double raw = range / count;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / power;
  const double nice = f < 1.5 ? 1.0 : (f < 3.5 ? 2.0 : (f < 7.5 ? 5.0 : 10.0));
  return nice * power;
}

std::string TickLabel(double value, double step) {
  char buffer[32];
  int decimals = 0;
  while (decimals < 6 && std::fabs(step * std::pow(10.0, decimals) -
                                   std::round(step * std::pow(10.0, decimals))) > 1e-6) {
    ++decimals;
  }
  if (std::fabs(value) < step * 1e-6) value = 0.0;  // no "-0"
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

}  // namespace funnelras::render::internal

#include "validators.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <system_error>

namespace funnelras::cli {

CLI::Validator WholeNumber(std::int64_t min, std::int64_t max) {
  const std::string range =
      max == std::numeric_limits<int>::max()
          ? "of at least " + std::to_string(min)
          : "in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  return CLI::Validator(
      [min, max, range](std::string& text) -> std::string {
        std::int64_t value = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, value);
        if (text.empty() || ec != std::errc() || ptr != end || value < min || value > max) {
          return "takes a whole number " + range + ", got \"" + text + "\"";
        }
        return "";
      },
      // The option's own text says the range where it matters; a range after every type
      // name ("N:in [0, 65535]") crowds the usage.
      "");
}

CLI::Validator PositiveNumber() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        errno = 0;
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size() || errno != 0 ||
            !std::isfinite(value) || !(value > 0.0)) {
          return "takes a positive number, got \"" + text + "\"";
        }
        return "";
      },
      "");
}

}  // namespace funnelras::cli

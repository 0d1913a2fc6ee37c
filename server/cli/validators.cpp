#include "validators.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <system_error>

#include "run_summary.h"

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

std::optional<std::pair<int, int>> ParsePair(const std::string& text, char separator) {
  const std::size_t at = text.find(separator);
  if (at == std::string::npos || at == 0 || at + 1 == text.size()) return std::nullopt;
  const auto whole = [](const std::string& part) -> std::optional<int> {
    if (part.empty() || part.size() > 9 || part.find_first_not_of("0123456789") != std::string::npos) {
      return std::nullopt;
    }
    return std::stoi(part);
  };
  const auto a = whole(text.substr(0, at));
  const auto b = whole(text.substr(at + 1));
  if (!a || !b) return std::nullopt;
  return std::pair{*a, *b};
}

namespace {

// The whole of `text` as a finite number, or nothing.
std::optional<double> FiniteNumber(const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno != 0 || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

}  // namespace

CLI::Validator PositiveNumber() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::optional<double> value = FiniteNumber(text);
        if (!value || !(*value > 0.0)) return "takes a positive number, got \"" + text + "\"";
        return "";
      },
      "");
}

CLI::Validator NonNegativeNumber(std::optional<double> below) {
  return CLI::Validator(
      [below](std::string& text) -> std::string {
        const std::optional<double> value = FiniteNumber(text);
        if (!value || !(*value >= 0.0) || (below && !(*value < *below))) {
          std::string range = "a number of at least 0";
          if (below) range += " and below " + Short(*below);
          return "takes " + range + ", got \"" + text + "\"";
        }
        return "";
      },
      "");
}

}  // namespace funnelras::cli

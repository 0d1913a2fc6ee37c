#pragma once
// CLI11 validators for the flags' values; CLI11 puts the flag's name before each message
// ("--port: 70000 is not in [0, 65535]").

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace funnelras::cli {

/// A whole number from `min` to `max`.
CLI::Validator WholeNumber(std::int64_t min, std::int64_t max);

/// "a<separator>b" as two whole numbers (at most 9 digits each), or nothing.
std::optional<std::pair<int, int>> ParsePair(const std::string& text, char separator);

/// A finite number greater than 0.
CLI::Validator PositiveNumber();

/// A finite number of at least 0; below `below` too when it is given.
CLI::Validator NonNegativeNumber(std::optional<double> below = std::nullopt);

/// A name that `parse` knows; `names` lists them for messages and the usage ("iso|top|side").
template <class T>
CLI::Validator NameOf(std::optional<T> (*parse)(std::string_view), std::string names) {
  return CLI::Validator(
      [parse, names](std::string& text) -> std::string {
        return parse(text) ? "" : "needs " + names + ", got \"" + text + "\"";
      },
      "");
}

}  // namespace funnelras::cli

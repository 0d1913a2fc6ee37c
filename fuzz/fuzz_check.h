#pragma once
// What the fuzz targets share: a failed check aborts (libFuzzer then reports the input), and
// the walk that finds a null where the result format expects a number.

#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

namespace funnelras::fuzz {

/// Prints `what` and aborts: libFuzzer saves the input as a crash.
[[noreturn]] inline void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz check failed: %s\n", what.c_str());
  std::abort();
}

/// Whether the result format (funnel-ras-result/1) lets `pointer` be null: a run's reason, the
/// metrics reach_time, min_clearance and clearance_tolerance, and a log entry's hit and choice.
bool NullAllowed(const std::string& pointer);

/// Fails on a non-finite number anywhere in `value`, and on a null the format does not allow
/// (nlohmann writes NaN and infinity as null). `pointer` is the RFC 6901 pointer of `value`.
void CheckResultNumbers(const nlohmann::json& value, const std::string& pointer = "");

}  // namespace funnelras::fuzz

#include "synthesize_query.h"

#include <charconv>
#include <cmath>
#include <string>
#include <system_error>

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

#include "printable.h"

namespace funnelras::http {
namespace {

ProblemDetails BadParameter(const std::string& name, const std::string& message) {
  const std::string text = "query parameter " + name + ": " + message;
  return {400, "invalid-parameter", "", text, {{"", text}}};
}

// A whole decimal number in [kMinSamples, kMaxSamples], the text all of it.
std::optional<std::size_t> ReadCount(const std::string& text) {
  std::size_t value = 0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  if (text.empty() || error != std::errc() || stop != end) return std::nullopt;
  if (value < kMinSamples || value > kMaxSamples) return std::nullopt;
  return value;
}

// A finite number > 0, the text all of it.
std::optional<double> ReadTolerance(const std::string& text) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  if (text.empty() || error != std::errc() || stop != end) return std::nullopt;
  if (!std::isfinite(value) || !(value > 0.0)) return std::nullopt;
  return value;
}

// A whole decimal number of milliseconds in [1, kMaxBudgetMs], the text all of it.
std::optional<std::chrono::milliseconds> ReadBudget(const std::string& text) {
  long value = 0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  if (text.empty() || error != std::errc() || stop != end) return std::nullopt;
  if (value < 1 || value > kMaxBudgetMs) return std::nullopt;
  return std::chrono::milliseconds(value);
}

}  // namespace

std::optional<SynthesizeQuery> ReadSynthesizeQuery(const httplib::Request& req,
                                                   ProblemDetails* problem) {
  SynthesizeQuery query;
  for (const auto& [name, value] : req.params) {
    if (req.params.count(name) > 1) {
      *problem = BadParameter(Printable(name), "given more than once");
      return std::nullopt;
    }
    if (name == "max_samples") {
      query.max_samples = ReadCount(value);
      if (!query.max_samples) {
        *problem = BadParameter(name, "takes a whole number in [" + std::to_string(kMinSamples) +
                                          ", " + std::to_string(kMaxSamples) + "], got \"" +
                                          Printable(value) + "\"");
        return std::nullopt;
      }
    } else if (name == "tolerance") {
      query.tolerance = ReadTolerance(value);
      if (!query.tolerance) {
        *problem = BadParameter(name, "takes a number > 0 in the state space's units, got \"" +
                                          Printable(value) + "\"");
        return std::nullopt;
      }
    } else if (name == "budget_ms") {
      query.budget = ReadBudget(value);
      if (!query.budget) {
        *problem = BadParameter(name, "takes a whole number of milliseconds in [1, " +
                                          std::to_string(kMaxBudgetMs) + "], got \"" +
                                          Printable(value) + "\"");
        return std::nullopt;
      }
    } else {
      *problem = BadParameter(Printable(name),
                              "unknown (max_samples, tolerance and budget_ms are known)");
      return std::nullopt;
    }
  }
  return query;
}

void ApplySampling(const SynthesizeQuery& query, const Scenario& scenario,
                   codec::ResultJsonOptions& options) {
  if (query.max_samples) options.max_samples = *query.max_samples;
  if (query.tolerance) {
    const Box& x = scenario.state_space;
    const double longest = (x.upper - x.lower).maxCoeff();
    // The codec takes the tolerance as a fraction of the longest side.
    if (longest > 0.0) options.path_tolerance = *query.tolerance / longest;
  }
}

}  // namespace funnelras::http

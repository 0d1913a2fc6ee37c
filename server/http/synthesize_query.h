#pragma once
// What a synthesize request may ask for in its query: the sampling, so a page is sent about
// what it draws (`?max_samples=N`, the input plots' samples a run, as
// ResultJsonOptions::max_samples; `?tolerance=T`, how far the drawn path may stray from the
// continuous one, in the state space's units: the page asks for about half a pixel), and
// `?budget_ms=B`, a wall-clock budget shorter than the server's (--budget-ms), so that an
// interactive page gets a partial answer quickly and asks again with the whole budget. A bad or
// unknown parameter is a 400 whose error names it.

#include <chrono>
#include <cstddef>
#include <optional>

#include "funnelras/codec.h"
#include "funnelras/scenario.h"
#include "httplib_fwd.h"
#include "problem_details.h"

namespace funnelras::http {

/// The bounds of max_samples: below 3 a run has no first, peak and last sample; above the
/// codec's default a page gains nothing it can draw.
inline constexpr std::size_t kMinSamples = 3;
inline constexpr std::size_t kMaxSamples = 2000;

/// The bounds of budget_ms: a whole number of milliseconds, at most an hour (a longer one is
/// the server's budget anyway).
inline constexpr long kMaxBudgetMs = 3'600'000;

struct SynthesizeQuery {
  std::optional<std::size_t> max_samples;
  std::optional<double> tolerance;  // in state units, > 0
  std::optional<std::chrono::milliseconds> budget;  // >= 1 ms; the server's when longer
};

/// The query of `req`, or the 400 that names the parameter that is unknown, given twice or
/// out of range (`problem`).
std::optional<SynthesizeQuery> ReadSynthesizeQuery(const httplib::Request& req,
                                                   ProblemDetails* problem);

/// `options` with the query's sampling for `scenario` (whose state space has been checked).
void ApplySampling(const SynthesizeQuery& query, const Scenario& scenario,
                   codec::ResultJsonOptions& options);

}  // namespace funnelras::http

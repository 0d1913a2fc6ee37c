#pragma once
// POST /api/v1/synthesize answered as a stream (Accept: application/x-ndjson): the result as
// codec::ResultStream's lines, each run's line sent as soon as the run is final, so a page
// draws the first run before the last is computed. Everything that can be refused is refused
// before the first line, as an ordinary problem+json answer; the synthesis itself runs while
// cpp-httplib writes the answer (its chunked content provider, on the connection's I/O thread),
// holding the request's CPU slot, within the request's budget, and it stops once the client has
// gone (the watchdog sees it close, or a write fails). With a client that accepts gzip each line
// is compressed and flushed on its own (cpp-httplib's gzip would hold the lines until the end).

#include <memory>
#include <vector>

#include "cpu_slots.h"
#include "funnelras/codec.h"
#include "funnelras/http_server.h"
#include "funnelras/problem.h"
#include "httplib_fwd.h"
#include "request_limits.h"

namespace funnelras::http {

inline constexpr const char* kNdjson = "application/x-ndjson";

/// Whether `req` asks for the stream: its Accept header names application/x-ndjson.
bool WantsStream(const httplib::Request& req);

/// What a streamed synthesis needs once its handler has returned.
struct StreamedSynthesis {
  Problem problem;
  RequestBudget budget;
  const ServerLimits& limits;
  const std::atomic<bool>& stopping;  // the server's
  codec::ResultJsonOptions options;
  std::shared_ptr<CpuSlots::Lease> slot;  // released once the synthesis is done
  std::vector<CpuSlots::Lease> spare;     // more slots, free when it began: a thread each

  /// Gives the CPU slots back (the synthesis is done, or will not be).
  void ReleaseSlots() {
    slot.reset();
    spare.clear();
  }
};

/// Answers 200 with the stream: sets the content provider that synthesizes and writes it.
void AnswerAsStream(const httplib::Request& req, httplib::Response& res,
                    std::shared_ptr<StreamedSynthesis> job);

}  // namespace funnelras::http

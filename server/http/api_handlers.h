#pragma once
// The handlers of API v1's JSON routes over one server's options (the snapshot route is
// snapshot_route.h's). They hold no state of their own, so any number run at once.

#include <atomic>
#include <memory>

#include <nlohmann/json.hpp>

#include "cpu_slots.h"
#include "example_store.h"
#include "funnelras/http_server.h"
#include "httplib_fwd.h"
#include "sessions.h"

namespace funnelras::http {

class ApiHandlers {
 public:
  /// `options` and `stopping` (raised by Stop()) must outlive the handlers.
  ApiHandlers(const ServerOptions& options, int threads, const std::atomic<bool>& stopping);

  /// GET /: reached only when the static mount found no index.html; a 404 that says so.
  void Root(httplib::Response& res) const;
  /// GET /api/v1/health: version, formats, threads, whether a renderer is built, limits and
  /// `load` (what the connections and the CPU slots carry now).
  void Health(httplib::Response& res, const nlohmann::json& load) const;
  /// The README as Markdown, read at each request; 404 naming --readme without one.
  void Readme(httplib::Response& res) const;
  /// GET /api/v1/examples.
  void ListExamples(httplib::Response& res) const;
  /// GET /api/v1/examples/{name}: the file as it is, a 500 if it is not JSON.
  void GetExample(const httplib::Request& req, httplib::Response& res) const;
  /// POST /api/v1/synthesize: scenario -> result, within the limits, sampled as the query asks
  /// (synthesize_query.h); as a stream of lines when the request accepts application/x-ndjson
  /// (synthesis_stream.h), which keeps `slot` until its synthesis is done.
  /// A newer request of `ticket`'s session (nullptr: none) stops it (sessions.h).
  void Synthesize(const httplib::Request& req, httplib::Response& res,
                  std::shared_ptr<CpuSlots::Lease> slot,
                  std::shared_ptr<const Sessions::Ticket> ticket) const;
  /// POST /api/v1/bounds: scenario -> the bounds its arena sets on ρ∞ and μ (arena_bounds.h),
  /// whatever the values of those two; a 422 when the arena itself is not valid.
  void Bounds(const httplib::Request& req, httplib::Response& res) const;

 private:
  const ServerOptions& options_;
  int threads_;
  const std::atomic<bool>& stopping_;
  ExampleStore examples_;
};

}  // namespace funnelras::http

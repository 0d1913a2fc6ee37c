#include "request_log.h"

#include <chrono>
#include <cstdio>
#include <optional>
#include <ostream>
#include <string>

#include "printable.h"

#include <httplib.h>

namespace funnelras::http {
namespace {

using Clock = std::chrono::steady_clock;

// The pre-routing handler, the route handler and the logger of one request all run on the
// same worker thread, one request after another, so a thread-local start time needs no
// bookkeeping per connection. Requests that never reach routing leave it empty.
thread_local std::optional<Clock::time_point> t_request_start;

}  // namespace

void RequestLog::MarkStart() { t_request_start = Clock::now(); }

void RequestLog::Write(const httplib::Request& req, const httplib::Response& res) {
  std::optional<Clock::time_point> start;
  start.swap(t_request_start);
  if (out_ == nullptr) return;
  std::string line = (req.method.empty() ? "-" : Printable(req.method)) + " " +
                     (req.path.empty() ? "-" : Printable(req.path)) + " " +
                     std::to_string(res.status);
  if (start) {
    const std::chrono::duration<double, std::milli> elapsed = Clock::now() - *start;
    char ms[32];
    std::snprintf(ms, sizeof ms, " %.1f ms", elapsed.count());
    line += ms;
  } else {
    line += " - ms";
  }
  line += '\n';
  const std::lock_guard<std::mutex> lock(mutex_);
  *out_ << line << std::flush;
}

}  // namespace funnelras::http

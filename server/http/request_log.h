#pragma once
// One line per request: METHOD PATH STATUS DURATION ms.

#include <iosfwd>
#include <mutex>

#include "httplib_fwd.h"

namespace funnelras::http {

class RequestLog {
 public:
  /// Lines go to `out`; nullptr: no log (the durations are still reset per request).
  explicit RequestLog(std::ostream* out) : out_(out) {}

  /// Marks the start of the request the calling worker thread is about to route.
  static void MarkStart();

  /// Writes the line of the request just answered on this thread, " - ms" for one that never
  /// reached routing (a malformed request line). Safe from every worker at once.
  void Write(const httplib::Request& req, const httplib::Response& res);

 private:
  std::ostream* out_;
  std::mutex mutex_;
};

}  // namespace funnelras::http

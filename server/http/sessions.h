#pragma once
// A page's synthesis requests as one session (the FunnelRAS-Session header): a request that
// names a session supersedes the one of that session still in hand, whose synthesis stops at
// once instead of when the watchdog sees its client go (the page aborts a stale request when a
// newer edit is sent). The superseded request still answers, with what it has, marked stopped,
// and a warning that says why. Requests without the header are in no session.
//
// Only requests in hand are kept (their tickets), so the registry holds at most one entry a
// request the server is serving.

#include <atomic>
#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "httplib_fwd.h"
#include "problem_details.h"

namespace funnelras::http {

inline constexpr const char* kSessionHeader = "FunnelRAS-Session";
/// A session's name: 1 to kMaxSessionLength of A-Z a-z 0-9 - . _ ~ (a page sends 32 hex digits).
inline constexpr std::size_t kMaxSessionLength = 64;

class Sessions {
 public:
  /// A request's place in its session, held while the request is served: it turns
  /// superseded() once a newer request of the session comes.
  class Ticket {
   public:
    Ticket(Sessions* sessions, std::string name) : sessions_(sessions), name_(std::move(name)) {}
    ~Ticket();
    Ticket(const Ticket&) = delete;
    Ticket& operator=(const Ticket&) = delete;

    const std::atomic<bool>& superseded() const { return superseded_; }

   private:
    friend class Sessions;
    Sessions* sessions_;
    std::string name_;
    std::atomic<bool> superseded_{false};
  };

  /// The ticket of `req`'s session, superseding the one in hand before it; nullptr (and no
  /// problem) without the header; nullopt, with the 400 in `problem`, when the header is not a
  /// session's name or is given twice.
  std::optional<std::shared_ptr<const Ticket>> Enter(const httplib::Request& req,
                                                     ProblemDetails* problem);

  /// Counters for /api/v1/health: the sessions with a request in hand now, and the requests
  /// that named a session and that were superseded since start.
  nlohmann::json Stats() const;

 private:
  void Leave(const Ticket& ticket);

  mutable std::mutex mutex_;
  std::map<std::string, Ticket*> latest_;  // a session's newest request in hand
  std::size_t entered_ = 0, superseded_ = 0;
};

}  // namespace funnelras::http

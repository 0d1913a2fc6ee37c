#pragma once
// The I/O side of the server: the threads that read requests and write answers, one per open
// connection (cpp-httplib's model), with the bounds cpp-httplib 0.11 does not have:
//
// - a total deadline per request: from the end of the last answer (or the accept), the next
//   request's head and body must be in within keep-alive idle + request timeout, and an
//   answer, once its handler returns, must be taken within the request timeout. cpp-httplib's
//   own timeouts are per read and per write, so a client that sends one byte every few
//   seconds held a worker for ever;
// - eviction: when every I/O thread is busy and connections wait for one, as many of the
//   connections that have waited longest for their next request (idle keep-alive or a
//   trickling head) are closed, so new clients are served at once instead of queueing
//   behind slow ones;
// - a client that goes away while its request is handled (it closed its end: a page aborting
//   a stale request does) is noticed by the watchdog within 20 ms, and ClientGone() turns
//   true, so the work done for nobody stops;
// - a graceful stop: on shutdown, connections with no request in hand are closed at once and
//   requests in hand get a grace period, then every client socket is closed.
//
// cpp-httplib hands the pool a closure per accepted connection, without its socket; the pool
// learns the socket from the process's open descriptors (the one connected socket on the
// server's port it does not know yet), right after the accept, on the accepting thread.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

// Include this header after the engine's: httplib.h's <resolv.h> defines `_res`.
#include <httplib.h>

namespace funnelras::http {

struct ConnectionLimits {
  std::size_t io_threads = 64;                  // connections served at once
  std::chrono::milliseconds keep_alive_idle{2000};  // cpp-httplib's wait for a next request
  std::chrono::milliseconds request_timeout{10000};
  std::chrono::milliseconds grace{5000};  // on shutdown, for requests in hand
  std::size_t max_queued = 4096;          // connections waiting for an I/O thread
};

class ConnectionPool final : public httplib::TaskQueue {
 public:
  /// `port` is the server's own (its connections are the sockets bound to it).
  ConnectionPool(int port, ConnectionLimits limits);
  ~ConnectionPool() override;
  ConnectionPool(const ConnectionPool&) = delete;
  ConnectionPool& operator=(const ConnectionPool&) = delete;

  void enqueue(std::function<void()> fn) override;
  /// Called by cpp-httplib once its accept loop has ended: the graceful stop above.
  void shutdown() override;

  /// The pool whose I/O thread calls, or nullptr on any other thread.
  static ConnectionPool* Current();

  // What the connection on the calling I/O thread is doing; called from the server's hooks.
  /// A request's head is in and it has no body to read: no deadline while it is handled.
  static void RequestInHand();
  /// Turns true once the client of the request in hand on this I/O thread has closed its end
  /// of the connection; nullptr on other threads. Valid while the request is handled.
  static const std::atomic<bool>* ClientGone();
  /// The answer in hand on this I/O thread can no longer be written (a streamed answer's write
  /// failed): ClientGone() turns true, as when the watchdog sees the client close.
  static void Abandon();
  /// A handler returned: its answer must be taken within the request timeout.
  static void Answering();
  /// The answer is written: the connection waits for its next request.
  static void Answered();

  /// Ends the answer written so far on this I/O thread's connection the way RFC 9112 asks of
  /// a server that closes with a request body unread: the write side is shut (the client reads
  /// the whole answer, then the end) and what the client still sends is read and dropped for
  /// at most `wait`. Closing at once resets the connection, and a client still sending the
  /// body of a refused request lost the answer (413) to the reset.
  static void LingeringClose(std::chrono::milliseconds wait);

  /// Counters for /api/v1/health.
  nlohmann::json Stats() const;

 private:
  enum class Phase { kWaiting, kInHand, kAnswering };
  struct Connection {
    int fd = -1;
    std::string peer;  // address and port, to tell a reused descriptor from its old owner
    Phase phase = Phase::kWaiting;
    std::chrono::steady_clock::time_point since;
    std::chrono::steady_clock::time_point started_at;
    bool started = false;  // an I/O thread runs it
    bool closed_by_pool = false;
    std::atomic<bool> gone{false};  // its client closed while a request was in hand
  };
  struct Task {
    std::shared_ptr<Connection> connection;  // nullptr: the socket was not found
    std::function<void()> run;
  };

  void Work();
  void Watch();
  std::shared_ptr<Connection> Register();
  void CloseLocked(Connection& connection);
  /// Closes as many connections waiting for a request as there are connections queued
  /// without a thread.
  void MakeRoomLocked();
  std::chrono::steady_clock::time_point DeadlineLocked(const Connection& connection) const;

  static thread_local Connection* t_current;
  static thread_local ConnectionPool* t_pool;

  const int port_;
  const ConnectionLimits limits_;
  mutable std::mutex mutex_;
  std::condition_variable work_ready_;
  std::condition_variable watch_wake_;
  std::deque<Task> queue_;
  std::vector<std::shared_ptr<Connection>> open_;  // registered and not yet finished
  std::size_t busy_ = 0;
  bool stopping_ = false;
  bool shut_down_ = false;
  // Counters since start.
  std::size_t accepted_ = 0, evicted_ = 0, timed_out_ = 0, refused_ = 0, unknown_ = 0,
              abandoned_ = 0;
  std::vector<std::thread> threads_;
  std::thread watchdog_;
};

}  // namespace funnelras::http

#pragma once
// The HTTP front door (API v1): the engine for the browser and for scripts.
//
// Routes, problem+json errors (RFC 9457), the bounds on each request and the static
// front-end live here; the engine and the codec do the work. Connections are served by a pool
// of I/O threads with a deadline per request; syntheses and renders run in a few CPU slots
// (the cores) under a wall-clock budget, so cheap requests never wait behind them.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace httplib {
class Server;
}

namespace funnelras {

/// What one request may ask for. A request over a bound gets a 4xx naming the bound and the
/// flag that sets it, never a hang or a crash.
struct ServerLimits {
  std::size_t max_body_bytes = std::size_t{1} << 20;  // --max-body
  std::size_t max_obstacles = 256;                    // --max-obstacles
  std::size_t max_starts = 16;                        // --max-starts
  double max_horizon = 120.0;                         // s, --max-horizon
  int max_iterations = 200;                           // --max-iterations
  int max_restarts = 50;                              // --max-restarts
  /// Wall-clock budget of one request, encoding or drawing its answer included; past it the
  /// engine stops cooperatively and the partial result is returned marked stopped
  /// (--budget-ms).
  std::chrono::milliseconds budget{10000};
  /// Numbers in one answer's trajectories and funnels, at most: past it every run is thinned
  /// to fewer samples and the answer says so in "thinned" (--max-response-numbers).
  std::size_t max_response_numbers = 250000;
};

struct ServerOptions {
  std::string host = "127.0.0.1";      // loopback unless asked otherwise
  int port = 8080;                     // 0: any free port (see port())
  std::filesystem::path web_dir;       // the static front-end; empty: none
  std::filesystem::path examples_dir;  // scenarios served under /api/v1/examples
  /// The README, served as Markdown under /api/v1/readme (the studio's help page renders it
  /// and its messages link to its sections); empty: none.
  std::filesystem::path readme_path;
  /// Host names requests may carry besides localhost, *.localhost, IP literals and `host`
  /// (--allow-host); any other gets 421, so a page on a name rebound to this machine cannot
  /// reach the API.
  std::vector<std::string> allowed_hosts;
  ServerLimits limits;
  /// Syntheses and renders at once (--threads); 0: hardware concurrency, at least 2. A
  /// request that finds them all busy waits up to queue_wait, then gets 503.
  int threads = 0;
  std::chrono::milliseconds queue_wait{10000};  // --queue-wait-ms
  /// Connections served at once (--io-threads): each open connection holds one of these
  /// while it sends its request or takes its answer; past them, the connection idle the
  /// longest is closed for a new one.
  int io_threads = 64;
  /// A request's head and body must be in, and an answer taken, within this long
  /// (--request-timeout-ms): a client trickling bytes is disconnected however it paces them.
  std::chrono::milliseconds request_timeout{10000};
  /// On Stop(), requests in hand get this long to finish before every connection is closed
  /// (--grace-ms).
  std::chrono::milliseconds grace{5000};
  std::ostream* log = nullptr;  // one line per request; nullptr: no request log
  /// A client that sends nothing for this long while the server waits for its request line,
  /// headers or body loses its connection, so a stalled client frees its worker
  /// (--read-timeout-ms). Between requests on a kept-alive connection the wait is 2 s.
  std::chrono::milliseconds read_timeout{5000};
  /// A client that takes nothing of a response for this long loses its connection
  /// (--write-timeout-ms).
  std::chrono::milliseconds write_timeout{5000};
  /// Whether a client on this machine (a loopback address) that accepts gzip gets it
  /// (--gzip-loopback). Off: over loopback, compressing costs both ends more than it saves.
  /// The studio's answer to a paper-fig drag (162 kB) takes the server about 1.7 ms to gzip,
  /// and the browser inflates it line by line; without either, the drag painted about 8 ms
  /// sooner (README, "Figures"). On for a proxy on this machine that passes answers on as
  /// they are to clients elsewhere.
  bool gzip_loopback = false;
};

/// One registered route, as the OpenAPI document names it ("/api/v1/examples/{name}").
struct RouteInfo {
  std::string method;  // "GET", "POST"
  std::string path;
};

/// The address cannot be bound: the port is taken (by another server, say) or not ours to use.
class BindError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class HttpServer {
 public:
  /// @throws std::invalid_argument if a limit is not positive or threads is negative.
  explicit HttpServer(ServerOptions options);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// Binds options.host:options.port (0: any free port). Returns the bound port.
  /// @throws BindError if the address cannot be bound.
  int Bind();
  /// Binds options.host on a free port, whatever options.port says. Returns the port.
  /// @throws BindError if no port can be bound.
  int BindToAnyPort();
  /// Serves until Stop(), on the calling thread. Binds first if not bound yet.
  /// Returns false if serving failed; true after a Stop().
  bool Listen();
  /// Bind() and Listen() on a thread of the server's own; Stop() joins it. Returns the port.
  int Start();
  /// Stops accepting, ends running syntheses early (their requests still get an answer) and
  /// waits until Listen() has returned. Safe from any thread, more than once, and before
  /// Listen() has begun (Listen() then returns at once).
  void Stop();

  /// The bound port, or 0 before binding.
  int port() const { return port_; }
  /// Syntheses and renders that run at once.
  int threads() const { return threads_; }
  const ServerOptions& options() const { return options_; }
  /// Every route with its method, for the test that keeps the OpenAPI document true.
  const std::vector<RouteInfo>& routes() const { return routes_; }
  /// The OpenAPI 3.1 document served at /api/v1/openapi.json.
  const nlohmann::json& openapi() const { return openapi_; }

 private:
  struct Impl;

  void Install();

  ServerOptions options_;
  int threads_ = 2;
  int port_ = 0;
  std::vector<RouteInfo> routes_;
  nlohmann::json openapi_;
  std::unique_ptr<httplib::Server> server_;
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stopping_{false};
  std::atomic<bool> listening_{false};
  std::thread thread_;  // only with Start()
};

/// The OpenAPI 3.1 document of API v1: every route, its request and response schemas (the
/// scenario and result formats as JSON Schema 2020-12) and the bounds `limits` sets.
nlohmann::json BuildOpenApi(const ServerLimits& limits);

}  // namespace funnelras

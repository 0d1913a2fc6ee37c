// The server's wiring and lifecycle: cpp-httplib's settings, the hooks that run around every
// request (the guard, the problem+json restatement of cpp-httplib's own errors, the log), the
// route list, and bind, listen, start and stop. What each hook and route does is in its own
// file beside this one.

#include "funnelras/http_server.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include <sys/socket.h>

#include "api_handlers.h"
#include "cpu_slots.h"
#include "error_answers.h"
#include "funnelras/codec.h"
#include "httplib_workarounds.h"
#include "jobs.h"
#include "json_body.h"
#include "job_routes.h"
#include "map_route.h"
#include "robustness_route.h"
#include "problem_details.h"
#include "request_guard.h"
#include "request_limits.h"
#include "request_log.h"
#include "route_table.h"
#include "sessions.h"
#include "printable.h"
#include "export_route.h"
#include "iterations_route.h"
#include "snapshot_route.h"
#include "static_files.h"

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

#include "connection_pool.h"  // a cpp-httplib TaskQueue: after httplib.h, for the same reason

namespace funnelras {

using http::SendJson;

// cpp-httplib's wait for a next request on a kept-alive connection.
constexpr int kKeepAliveSeconds = 2;

namespace {

std::vector<std::string> ServedHosts(const ServerOptions& options) {
  std::vector<std::string> hosts = options.allowed_hosts;
  hosts.push_back(options.host);
  return hosts;
}

}  // namespace

struct HttpServer::Impl {
  explicit Impl(HttpServer& owner)
      : server(owner),
        log(owner.options_.log),
        api(owner.options_, owner.threads_, owner.stopping_),
        snapshot(owner.options_.limits, owner.stopping_),
        exporter(owner.options_.limits, owner.stopping_),
        iterations(owner.options_.limits, owner.stopping_),
        guard(ServedHosts(owner.options_), owner.options_.limits.max_body_bytes),
        files(owner.options_.web_dir),
        cpu(static_cast<std::size_t>(owner.threads_), owner.options_.queue_wait),
        jobs(cpu),
        map(owner.options_.limits, jobs),
        robustness(owner.options_.limits, jobs) {}

  /// Registers a route on the server and in its route list.
  void Add(const std::string& method, const std::string& path, http::RouteTable::Handler handler) {
    server.routes_.push_back(routes.Add(*server.server_, method, path, std::move(handler)));
  }

  /// A handler that holds a CPU slot: the slot is freed when its last holder lets it go (a
  /// streamed answer keeps it past the handler's return, while it synthesizes).
  using SlotHandler = std::function<void(const httplib::Request&, httplib::Response&,
                                         std::shared_ptr<http::CpuSlots::Lease>)>;

  /// A route that computes (synthesis, rendering): it runs in a CPU slot, or is refused with
  /// 503 when none comes free within --queue-wait-ms.
  http::RouteTable::Handler InCpuSlot(http::RouteTable::Handler handler) {
    return InCpuSlot(SlotHandler(
        [handler = std::move(handler)](const httplib::Request& req, httplib::Response& res,
                                       std::shared_ptr<http::CpuSlots::Lease>) {
          handler(req, res);
        }));
  }
  http::RouteTable::Handler InCpuSlot(SlotHandler handler) {
    return [this, handler = std::move(handler)](const httplib::Request& req,
                                                httplib::Response& res) {
      RunInCpuSlot(req, res, handler);
    };
  }
  /// Runs `handler` in a CPU slot now, or answers 503 when none comes free in time.
  void RunInCpuSlot(const httplib::Request& req, httplib::Response& res,
                    const SlotHandler& handler) {
    auto lease = cpu.Acquire();
    if (!lease) {
      const bool stopping = server.stopping_.load();
      http::SendProblem(
          res, {503, stopping ? "shutting-down" : "busy", "Service Unavailable",
                stopping ? std::string("the server is shutting down")
                         : "every CPU slot (" + std::to_string(server.threads_) +
                               ", --threads) stayed busy for " +
                               std::to_string(cpu.max_wait().count()) +
                               " ms (--queue-wait-ms): try again shortly",
                {}});
      // About one budget: by then a slot has come free.
      const auto budget = std::chrono::duration_cast<std::chrono::seconds>(
          server.options_.limits.budget + std::chrono::milliseconds(999));
      res.set_header("Retry-After", std::to_string(std::max<long long>(1, budget.count())));
      return;
    }
    handler(req, res, std::make_shared<http::CpuSlots::Lease>(std::move(*lease)));
  }

  /// What the server is carrying, for /api/v1/health.
  nlohmann::json Load() const {
    const http::ConnectionPool* pool = http::ConnectionPool::Current();
    return {{"connections", pool ? pool->Stats() : nlohmann::json(nullptr)}, {"cpu", cpu.Stats()},
            {"jobs", jobs.Stats()}, {"sessions", sessions.Stats()}};
  }

  HttpServer& server;
  http::RouteTable routes;
  http::RequestLog log;
  http::ApiHandlers api;
  http::SnapshotRoute snapshot;
  http::ExportRoute exporter;
  http::IterationsRoute iterations;
  http::RequestGuard guard;
  http::StaticFiles files;
  http::Sessions sessions;  // before cpu: a streamed synthesis holds its ticket and its slot
  http::CpuSlots cpu;
  http::JobStore jobs;  // after cpu: its worker holds a slot until it is stopped
  http::MapRoute map;
  http::RobustnessRoute robustness;
};

HttpServer::HttpServer(ServerOptions options)
    : options_(std::move(options)), server_(std::make_unique<httplib::Server>()) {
  http::CheckLimits(options_.limits);
  if (options_.threads < 0) throw std::invalid_argument("HttpServer: threads must be >= 0");
  if (options_.read_timeout.count() <= 0 || options_.write_timeout.count() <= 0) {
    throw std::invalid_argument("HttpServer: read and write timeouts must be positive");
  }
  const int hardware = static_cast<int>(std::thread::hardware_concurrency());
  threads_ = std::max(2, options_.threads > 0 ? options_.threads : hardware);
  if (options_.io_threads < 2 || options_.request_timeout.count() <= 0 ||
      options_.queue_wait.count() < 0 || options_.grace.count() < 0) {
    throw std::invalid_argument(
        "HttpServer: io_threads must be >= 2, request_timeout positive, queue_wait and grace "
        ">= 0");
  }
  openapi_ = BuildOpenApi(options_.limits);
  impl_ = std::make_unique<Impl>(*this);
  Install();
}

HttpServer::~HttpServer() { Stop(); }

void HttpServer::Install() {
  httplib::Server& http = *server_;
  http::ConnectionLimits connections;
  connections.io_threads = static_cast<std::size_t>(options_.io_threads);
  connections.keep_alive_idle = std::chrono::seconds(kKeepAliveSeconds);
  connections.request_timeout = options_.request_timeout;
  connections.grace = options_.grace;
  // cpp-httplib makes the pool when it starts listening, after the bind: the port is known.
  http.new_task_queue = [this, connections] { return new http::ConnectionPool(port_, connections); };
  // cpp-httplib's default sets SO_REUSEPORT, so a second server on a taken port started and
  // the kernel split the connections between the two. SO_REUSEADDR alone lets a restart
  // bind over connections in TIME_WAIT and makes a second server fail to bind.
  http.set_socket_options([](int socket) {
    int yes = 1;
    setsockopt(socket, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  http.set_payload_max_length(options_.limits.max_body_bytes);
  // Headers and body go out in separate writes; without this, Nagle and delayed ACKs add
  // ~40 ms to every keep-alive response.
  http.set_tcp_nodelay(true);
  // An idle keep-alive connection holds an I/O thread; the pool closes the idlest one when
  // it needs the thread.
  http.set_keep_alive_timeout(kKeepAliveSeconds);
  // Per read and per write; the pool's deadline bounds a whole request.
  http.set_read_timeout(options_.read_timeout);
  http.set_write_timeout(options_.write_timeout);
  http.set_default_headers({{"X-Content-Type-Options", "nosniff"}});

  Impl& impl = *impl_;
  impl.files.Mount(http);
  http.set_pre_routing_handler([&impl, gzip_loopback = options_.gzip_loopback](
                                   const httplib::Request& req, httplib::Response& res) {
    http::RequestLog::MarkStart();
    if (auto problem = impl.guard.Refused(req)) {
      http::SendProblem(res, *problem);
      // The body (if any) is unread: this connection cannot carry another request.
      http::EndConnectionAfter(res);
      return httplib::Server::HandlerResponse::Handled;
    }
    const bool api = req.path.rfind("/api/", 0) == 0;
    if (!api && (req.method == "GET" || req.method == "HEAD") && impl.files.Escapes(req.path)) {
      http::SendProblem(res, {404, "not-found", "", "no route for " + req.method + " " +
                                                        http::Printable(req.path), {}});
      return httplib::Server::HandlerResponse::Handled;
    }
    // The Request object is the server's own non-const local, so writing it is defined.
    auto& request = const_cast<httplib::Request&>(req);
    http::RefuseEncoding(request, "br");
    if (!gzip_loopback && http::IsLoopback(req.remote_addr)) http::RefuseEncoding(request, "gzip");
    http::LimitRanges(request);
    // With no body to read, the request is in hand: its deadline now bounds the answer.
    if (req.get_header_value<std::uint64_t>("Content-Length") == 0) http::ConnectionPool::Answering();
    return httplib::Server::HandlerResponse::Unhandled;
  });
  http.set_post_routing_handler([&impl](const httplib::Request& req, httplib::Response& res) {
    if (req.path.rfind("/api/", 0) == 0) {
      // Answers are computed per request: no cache may keep one (nor a scenario sent).
      res.set_header("Cache-Control", "no-store");
    } else {
      res.set_header("Content-Security-Policy", impl.files.policy());
    }
  });
  http.set_error_handler(httplib::Server::HandlerWithResponse(
      [&impl, max_body = options_.limits.max_body_bytes](const httplib::Request& req,
                                                          httplib::Response& res) {
        return http::RestateAsProblem(req, res, impl.routes, max_body)
                   ? httplib::Server::HandlerResponse::Handled
                   : httplib::Server::HandlerResponse::Unhandled;
      }));
  http.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr error) {
        http::SendInternalError(res, std::move(error));
      });
  http.set_logger([&impl](const httplib::Request& req, const httplib::Response& res) {
    impl.log.Write(req, res);
    http::ConnectionPool::Answered();
  });

  impl.Add("GET", "/",
           [&impl](const httplib::Request&, httplib::Response& res) { impl.api.Root(res); });
  impl.Add("GET", "/api/v1/health", [&impl](const httplib::Request&, httplib::Response& res) {
    impl.api.Health(res, impl.Load());
  });
  impl.Add("GET", "/api/v1/readme",
           [&impl](const httplib::Request&, httplib::Response& res) { impl.api.Readme(res); });
  impl.Add("GET", "/api/v1/openapi.json",
           [this](const httplib::Request&, httplib::Response& res) { SendJson(res, openapi_); });
  impl.Add("GET", "/api/v1/models", [](const httplib::Request&, httplib::Response& res) {
    SendJson(res, codec::ModelsToJson());
  });
  impl.Add("GET", "/api/v1/params", [](const httplib::Request&, httplib::Response& res) {
    SendJson(res, codec::ParamTableToJson());
  });
  impl.Add("GET", "/api/v1/examples", [&impl](const httplib::Request&, httplib::Response& res) {
    impl.api.ListExamples(res);
  });
  impl.Add("GET", "/api/v1/examples/{name}",
           [&impl](const httplib::Request& req, httplib::Response& res) {
             impl.api.GetExample(req, res);
           });
  // A request of a page's session supersedes its stale one before it waits for a CPU slot: the
  // stale synthesis stops at once and gives its slots back.
  impl.Add("POST", "/api/v1/synthesize",
           [&impl](const httplib::Request& req, httplib::Response& res) {
             http::ProblemDetails refused;
             auto ticket = impl.sessions.Enter(req, &refused);
             if (!ticket) {
               http::SendProblem(res, refused);
               return;
             }
             impl.RunInCpuSlot(req, res,
                               [&impl, &ticket](const httplib::Request& r, httplib::Response& answer,
                                                std::shared_ptr<http::CpuSlots::Lease> slot) {
                                 impl.api.Synthesize(r, answer, std::move(slot), std::move(*ticket));
                               });
           });
  impl.Add("POST", "/api/v1/bounds", [&impl](const httplib::Request& req, httplib::Response& res) {
    impl.api.Bounds(req, res);
  });
  impl.Add("POST", "/api/v1/snapshot",
           impl.InCpuSlot([&impl](const httplib::Request& req, httplib::Response& res) {
             impl.snapshot.Answer(req, res);
           }));
  impl.Add("POST", "/api/v1/map", [&impl](const httplib::Request& req, httplib::Response& res) {
    impl.map.Answer(req, res);
  });
  impl.Add("POST", "/api/v1/robustness",
           [&impl](const httplib::Request& req, httplib::Response& res) {
             impl.robustness.Answer(req, res);
           });
  impl.Add("GET", "/api/v1/jobs/{id}", [&impl](const httplib::Request& req, httplib::Response& res) {
    http::AnswerJobStatus(impl.jobs, req, res);
  });
  impl.Add("GET", "/api/v1/jobs/{id}/result",
           [&impl](const httplib::Request& req, httplib::Response& res) {
             http::AnswerJobResult(impl.jobs, req, res);
           });
  impl.Add("POST", "/api/v1/jobs/{id}/cancel",
           [&impl](const httplib::Request& req, httplib::Response& res) {
             http::AnswerJobCancel(impl.jobs, req, res);
           });
  impl.Add("POST", "/api/v1/export",
           impl.InCpuSlot([&impl](const httplib::Request& req, httplib::Response& res) {
             impl.exporter.Answer(req, res);
           }));
  impl.Add("POST", "/api/v1/iterations",
           impl.InCpuSlot([&impl](const httplib::Request& req, httplib::Response& res) {
             impl.iterations.Answer(req, res);
           }));
}

int HttpServer::Bind() {
  if (options_.port == 0) return BindToAnyPort();
  if (port_ != 0) return port_;
  if (!server_->bind_to_port(options_.host, options_.port)) {
    throw BindError("cannot bind " + options_.host + ":" + std::to_string(options_.port) +
                    ": the port is in use (another server?) or not this user's to bind");
  }
  port_ = options_.port;
  return port_;
}

int HttpServer::BindToAnyPort() {
  if (port_ != 0) return port_;
  const int port = server_->bind_to_any_port(options_.host);
  if (port <= 0) throw BindError("cannot bind " + options_.host + " on any port");
  port_ = port;
  return port_;
}

bool HttpServer::Listen() {
  if (port_ == 0) Bind();
  // listening_ is raised before stopping_ is read, and Stop() raises stopping_ before it
  // reads listening_: whichever comes second sees the other, so no Stop() is lost.
  listening_.store(true);
  bool ok = true;
  if (!stopping_.load()) ok = server_->listen_after_bind();
  listening_.store(false);
  return ok;
}

int HttpServer::Start() {
  const int port = Bind();
  thread_ = std::thread([this] { Listen(); });
  return port;
}

void HttpServer::Stop() {
  stopping_.store(true);
  impl_->cpu.Close();
  impl_->jobs.Stop();
  // cpp-httplib's stop() is a no-op until its accept loop runs; repeat it until Listen() is
  // out, so a Stop() that races the start of Listen() still ends it.
  while (listening_.load()) {
    server_->stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
}

}  // namespace funnelras

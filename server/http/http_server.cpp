// The server's wiring and lifecycle: cpp-httplib's settings, the hooks that run around every
// request (the guard, the problem+json restatement of cpp-httplib's own errors, the log), the
// route list, and bind, listen, start and stop. What each hook and route does is in its own
// file beside this one.

#include "funnelras/http_server.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include "api_handlers.h"
#include "error_answers.h"
#include "funnelras/codec.h"
#include "httplib_workarounds.h"
#include "json_body.h"
#include "problem_details.h"
#include "request_guard.h"
#include "request_limits.h"
#include "request_log.h"
#include "route_table.h"
#include "snapshot_route.h"
#include "static_files.h"

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

namespace funnelras {

using http::SendJson;

struct HttpServer::Impl {
  explicit Impl(HttpServer& owner)
      : server(owner),
        log(owner.options_.log),
        api(owner.options_, owner.threads_, owner.stopping_),
        snapshot(owner.options_.limits, owner.stopping_) {}

  /// Registers a route on the server and in its route list.
  void Add(const std::string& method, const std::string& path, http::RouteTable::Handler handler) {
    server.routes_.push_back(routes.Add(*server.server_, method, path, std::move(handler)));
  }

  HttpServer& server;
  http::RouteTable routes;
  http::RequestLog log;
  http::ApiHandlers api;
  http::SnapshotRoute snapshot;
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
  openapi_ = BuildOpenApi(options_.limits);
  impl_ = std::make_unique<Impl>(*this);
  Install();
}

HttpServer::~HttpServer() { Stop(); }

void HttpServer::Install() {
  httplib::Server& http = *server_;
  const int threads = threads_;
  http.new_task_queue = [threads] {
    return new httplib::ThreadPool(static_cast<std::size_t>(threads));
  };
  http.set_payload_max_length(options_.limits.max_body_bytes);
  // Headers and body go out in separate writes; without this, Nagle and delayed ACKs add
  // ~40 ms to every keep-alive response.
  http.set_tcp_nodelay(true);
  // An idle keep-alive connection holds a worker; keep that short so the pool serves work.
  http.set_keep_alive_timeout(2);
  // A stalled client holds a worker only this long (per read or write, not per request).
  http.set_read_timeout(options_.read_timeout);
  http.set_write_timeout(options_.write_timeout);
  http.set_default_headers({{"X-Content-Type-Options", "nosniff"}});
  http::ServeStaticFiles(http, options_.web_dir);

  Impl& impl = *impl_;
  http.set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    http::RequestLog::MarkStart();
    if (const auto problem = http::RefusedRequest(req)) {
      http::SendProblem(res, *problem);
      // The body (if any) is unread: this connection cannot carry another request.
      http::EndConnectionAfter(res);
      return httplib::Server::HandlerResponse::Handled;
    }
    // The Request object is the server's own non-const local, so writing its headers is
    // defined.
    http::RefuseBrotli(const_cast<httplib::Request&>(req));
    return httplib::Server::HandlerResponse::Unhandled;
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
  });

  impl.Add("GET", "/",
           [&impl](const httplib::Request&, httplib::Response& res) { impl.api.Root(res); });
  impl.Add("GET", "/api/v1/health",
           [&impl](const httplib::Request&, httplib::Response& res) { impl.api.Health(res); });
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
  impl.Add("POST", "/api/v1/synthesize",
           [&impl](const httplib::Request& req, httplib::Response& res) {
             impl.api.Synthesize(req, res);
           });
  impl.Add("POST", "/api/v1/snapshot",
           [&impl](const httplib::Request& req, httplib::Response& res) {
             impl.snapshot.Answer(req, res);
           });
}

int HttpServer::Bind() {
  if (options_.port == 0) return BindToAnyPort();
  if (port_ != 0) return port_;
  if (!server_->bind_to_port(options_.host, options_.port)) {
    throw std::runtime_error("cannot bind " + options_.host + ":" + std::to_string(options_.port));
  }
  port_ = options_.port;
  return port_;
}

int HttpServer::BindToAnyPort() {
  if (port_ != 0) return port_;
  const int port = server_->bind_to_any_port(options_.host);
  if (port <= 0) throw std::runtime_error("cannot bind " + options_.host + " on any port");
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
  // cpp-httplib's stop() is a no-op until its accept loop runs; repeat it until Listen() is
  // out, so a Stop() that races the start of Listen() still ends it.
  while (listening_.load()) {
    server_->stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
}

}  // namespace funnelras

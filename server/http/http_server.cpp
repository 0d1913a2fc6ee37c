#include "funnelras/http_server.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <exception>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <ostream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "funnelras/codec.h"
#include "funnelras/error.h"
#include "funnelras/scenario.h"
#include "funnelras/stop.h"
#include "funnelras/synthesize.h"
#include "funnelras/version.h"
#ifdef FUNNELRAS_HAVE_RENDER
#include "funnelras/render.h"
#include "funnelras/snapshot.h"
#endif

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

namespace funnelras {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using Json = nlohmann::json;

constexpr const char* kJson = "application/json";
constexpr const char* kProblemJson = "application/problem+json";
constexpr const char* kProblemTypePrefix = "urn:funnelras:problem:";

// The pre-routing handler, the route handler and the logger of one request all run on the
// same worker thread, one request after another, so a thread-local start time needs no
// bookkeeping per connection. Requests that never reach routing (a malformed request line)
// leave it empty and are logged without a duration.
thread_local std::optional<Clock::time_point> t_request_start;

const char* StatusTitle(int status) {
  switch (status) {
    case 400:
      return "Bad Request";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 408:
      return "Request Timeout";
    case 411:
      return "Length Required";
    case 413:
      return "Content Too Large";
    case 414:
      return "URI Too Long";
    case 415:
      return "Unsupported Media Type";
    case 416:
      return "Range Not Satisfiable";
    case 422:
      return "Unprocessable Content";
    case 431:
      return "Request Header Fields Too Large";
    case 500:
      return "Internal Server Error";
    case 501:
      return "Not Implemented";
    case 503:
      return "Service Unavailable";
    default:
      return status >= 500 ? "Server Error" : "Client Error";
  }
}

struct Problem {
  int status = 500;
  std::string type;  // slug after kProblemTypePrefix
  std::string title;
  std::string detail;
  std::vector<FieldError> errors;
};

void SendProblem(httplib::Response& res, const Problem& problem) {
  Json errors = Json::array();
  for (const auto& error : problem.errors) {
    errors.push_back({{"pointer", error.pointer}, {"message", error.message}});
  }
  const Json body = {
      {"type", kProblemTypePrefix + problem.type},
      {"title", problem.title.empty() ? StatusTitle(problem.status) : problem.title},
      {"status", problem.status},
      {"detail", problem.detail},
      {"errors", std::move(errors)},
  };
  res.status = problem.status;
  res.set_content(body.dump(-1, ' ', false, Json::error_handler_t::replace), kProblemJson);
}

// Sends what `res` holds, then ends the connection. cpp-httplib decides before routing
// whether a connection carries another request, and a "Connection: close" header does not
// change its mind: the bytes after a refused head (an unread body) would be read as the next
// request. A content provider that reports failure once it has written the whole body does.
void EndConnectionAfter(httplib::Response& res) {
  if (res.body.empty()) return;
  auto body = std::make_shared<const std::string>(std::move(res.body));
  res.body.clear();
  const std::string type = res.get_header_value("Content-Type");
  res.headers.erase("Content-Type");
  res.set_header("Connection", "close");
  res.set_content_provider(
      body->size(), type.c_str(),
      [body](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
        sink.write(body->data() + offset, length);
        return false;
      });
}

void SendJson(httplib::Response& res, const Json& body) {
  res.status = 200;
  res.set_content(body.dump(-1, ' ', false, Json::error_handler_t::replace), kJson);
}

std::string FormatNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

// Bytes a log line must not carry verbatim (a decoded path may hold %0A and forge lines).
std::string Printable(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte >= 0x7f) {
      char escaped[4];
      std::snprintf(escaped, sizeof escaped, "%%%02X", byte);
      out += escaped;
    } else {
      out += c;
    }
  }
  return out;
}

std::string Lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// "application/json; charset=utf-8" is JSON; "text/plain" and a missing header are not.
bool IsJsonMediaType(const std::string& content_type) {
  std::string media = content_type.substr(0, content_type.find(';'));
  const auto first = media.find_first_not_of(" \t");
  const auto last = media.find_last_not_of(" \t");
  if (first == std::string::npos) return false;
  media = Lowercase(media.substr(first, last - first + 1));
  return media == "application/json";
}

// Example names are file stems; anything else (dots, slashes, "..") is not an example, so a
// name can never reach outside the examples directory.
bool IsExampleName(const std::string& name) {
  if (name.empty() || name.size() > 128) return false;
  return std::all_of(name.begin(), name.end(),
                     [](unsigned char c) { return std::isalnum(c) != 0 || c == '-' || c == '_'; });
}

std::optional<std::string> ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// "/api/v1/examples/{name}" -> "/api/v1/examples/([^/]+)", so the route table and the
// OpenAPI document share one spelling of each path.
std::string PatternOf(const std::string& openapi_path) {
  static const std::regex kParameter(R"(\{[A-Za-z_][A-Za-z0-9_]*\})");
  return std::regex_replace(openapi_path, kParameter, "([^/]+)");
}

bool IsHttpMethod(const std::string& method) {
  static const char* const kMethods[] = {"GET",     "HEAD",    "POST",  "PUT",  "DELETE",
                                         "CONNECT", "OPTIONS", "TRACE", "PATCH"};
  return std::any_of(std::begin(kMethods), std::end(kMethods),
                     [&](const char* known) { return method == known; });
}

// More header fields than any client of ours sends (a browser sends about 15).
constexpr std::size_t kMaxHeaderFields = 100;

// What cpp-httplib 0.11.4 would take on trust, checked before it reads a body: it reads a
// chunked body of any size (--max-body bounds only a Content-Length), reads "-1" or "abc" as
// a length, takes the first of two different lengths, keeps a decoded NUL in the path (the
// file open stops there: "/index.html%00.png" served index.html as image/png) and keeps any
// number of header fields.
std::optional<Problem> RefusedRequest(const httplib::Request& req) {
  // The server adds REMOTE_ADDR and REMOTE_PORT to the client's fields.
  if (req.headers.size() > kMaxHeaderFields + 2) {
    return Problem{431, "too-many-headers", "",
                   std::to_string(req.headers.size()) + " header fields: at most " +
                       std::to_string(kMaxHeaderFields) + " per request",
                   {}};
  }
  if (req.has_header("Transfer-Encoding")) {
    return Problem{411, "length-required", "",
                   "a request body must come with a Content-Length (Transfer-Encoding \"" +
                       Printable(req.get_header_value("Transfer-Encoding")) +
                       "\" is not accepted)",
                   {}};
  }
  const auto lengths = req.headers.equal_range("Content-Length");
  for (auto it = lengths.first; it != lengths.second; ++it) {
    const std::string& value = it->second;
    const bool digits = !value.empty() && value.size() <= 18 &&
                        std::all_of(value.begin(), value.end(),
                                    [](unsigned char c) { return std::isdigit(c) != 0; });
    if (!digits || value != lengths.first->second) {
      return Problem{400, "bad-request", "",
                     "invalid Content-Length \"" + Printable(value) +
                         "\": one length, in decimal digits",
                     {}};
    }
  }
  if (req.path.find('\0') != std::string::npos) {
    // Like every other path that names nothing: a 404, whatever the bytes around it.
    return Problem{404, "not-found", "",
                   "no route for " + Printable(req.method) + " " + Printable(req.path) +
                       ": a path holding a NUL byte (%00) names nothing",
                   {}};
  }
  return std::nullopt;
}

Json LimitsToJson(const ServerLimits& limits) {
  return {
      {"max_body_bytes", limits.max_body_bytes}, {"max_obstacles", limits.max_obstacles},
      {"max_starts", limits.max_starts},         {"max_horizon", limits.max_horizon},
      {"max_iterations", limits.max_iterations}, {"max_restarts", limits.max_restarts},
      {"budget_ms", limits.budget.count()},
  };
}

}  // namespace

struct HttpServer::Impl {
  using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;

  struct Route {
    RouteInfo info;
    std::regex pattern;
  };

  explicit Impl(HttpServer& owner) : server(owner) {}

  void Add(const std::string& method, const std::string& path, Handler handler);
  std::vector<std::string> AllowedMethods(const std::string& path) const;

  void Health(httplib::Response& res) const;
  void ListExamples(httplib::Response& res) const;
  void GetExample(const httplib::Request& req, httplib::Response& res) const;
  void Synthesize(const httplib::Request& req, httplib::Response& res) const;
  void Snapshot(const httplib::Request& req, httplib::Response& res) const;
  /// The JSON body of a POST to `route`, or nothing after answering 415 or 400.
  std::optional<Json> ReadJsonBody(const httplib::Request& req, httplib::Response& res,
                                   const char* route) const;
#ifdef FUNNELRAS_HAVE_RENDER
  // The server's one renderer, created on first use; nullptr (and why) when no GL context.
  render::Renderer* SharedRenderer(std::string* why) const;
  mutable std::mutex renderer_mutex;
  mutable std::unique_ptr<render::Renderer> shared_renderer;
  mutable std::string renderer_error;
#endif
  void Root(httplib::Response& res) const;

  httplib::Server::HandlerResponse OnError(const httplib::Request& req,
                                           httplib::Response& res) const;
  void Log(const httplib::Request& req, const httplib::Response& res);

  std::vector<FieldError> RawLimitErrors(const Json& doc) const;
  std::vector<FieldError> LimitErrors(const Scenario& scenario) const;

  HttpServer& server;
  std::vector<Route> routes;
  std::mutex log_mutex;
};

void HttpServer::Impl::Add(const std::string& method, const std::string& path, Handler handler) {
  // An exception never leaves a handler: the client gets a 500 problem, the worker lives on.
  // (The server's exception handler is a second net for anything thrown outside handlers.)
  auto guarded = [handler = std::move(handler)](const httplib::Request& req,
                                                httplib::Response& res) {
    try {
      handler(req, res);
    } catch (const std::exception& e) {
      SendProblem(res, {500, "internal-error", "", std::string("internal error: ") + e.what(), {}});
    } catch (...) {
      SendProblem(res, {500, "internal-error", "", "internal error", {}});
    }
  };
  const std::string pattern = PatternOf(path);
  if (method == "GET") {
    server.server_->Get(pattern, std::move(guarded));
  } else if (method == "POST") {
    server.server_->Post(pattern, httplib::Server::Handler(std::move(guarded)));
  } else {
    throw std::logic_error("HttpServer: no registration for method " + method);
  }
  routes.push_back({{method, path}, std::regex(pattern)});
  server.routes_.push_back({method, path});
}

std::vector<std::string> HttpServer::Impl::AllowedMethods(const std::string& path) const {
  std::vector<std::string> allowed;
  for (const auto& route : routes) {
    if (!std::regex_match(path, route.pattern)) continue;
    allowed.push_back(route.info.method);
    if (route.info.method == "GET") allowed.push_back("HEAD");
  }
  return allowed;
}

void HttpServer::Impl::Health(httplib::Response& res) const {
  SendJson(res, {
                    {"status", "ok"},
                    {"service", "funnelras"},
                    {"version", kVersion},
                    {"formats",
                     {{"scenario", codec::kScenarioFormat}, {"result", codec::kResultFormat}}},
                    {"threads", server.threads_},
#ifdef FUNNELRAS_HAVE_RENDER
                    {"renderer", true},
#else
                    {"renderer", false},
#endif
                    {"limits", LimitsToJson(server.options_.limits)},
                });
}

void HttpServer::Impl::ListExamples(httplib::Response& res) const {
  std::vector<fs::path> files;
  std::error_code ec;
  const fs::path& dir = server.options_.examples_dir;
  if (!dir.empty() && fs::is_directory(dir, ec)) {
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const fs::path& file = entry.path();
      if (entry.is_regular_file(ec) && file.extension() == ".json" &&
          IsExampleName(file.stem().string())) {
        files.push_back(file);
      }
    }
  }
  std::sort(files.begin(), files.end());
  Json list = Json::array();
  for (const auto& file : files) {
    std::string description;
    if (const auto text = ReadFile(file)) {
      // A broken example still shows in the list; fetching it tells what is wrong.
      try {
        const Json doc = codec::ParseJson(*text);
        if (doc.is_object() && doc.contains("description") && doc["description"].is_string()) {
          description = doc["description"].get<std::string>();
        }
      } catch (const ScenarioError&) {
      }
    }
    list.push_back({{"name", file.stem().string()},
                    {"description", description},
                    {"file", file.filename().string()}});
  }
  SendJson(res, list);
}

void HttpServer::Impl::GetExample(const httplib::Request& req, httplib::Response& res) const {
  const std::string name = req.matches[1].str();
  const Problem not_found{404, "not-found", "", "no example named \"" + name + "\"", {}};
  if (!IsExampleName(name) || server.options_.examples_dir.empty()) {
    SendProblem(res, not_found);
    return;
  }
  const auto text = ReadFile(server.options_.examples_dir / (name + ".json"));
  if (!text) {
    SendProblem(res, not_found);
    return;
  }
  try {
    (void)codec::ParseJson(*text);
  } catch (const ScenarioError& e) {
    SendProblem(res, {500, "internal-error", "",
                      "example \"" + name + "\" is not JSON: " + e.what(), e.errors()});
    return;
  }
  res.status = 200;
  res.set_content(*text, kJson);
}

std::vector<FieldError> HttpServer::Impl::RawLimitErrors(const Json& doc) const {
  // Counted before decoding, so an oversized request costs no decoding work.
  const ServerLimits& limits = server.options_.limits;
  std::vector<FieldError> errors;
  if (!doc.is_object()) return errors;
  const auto count = [&](const char* key) -> std::size_t {
    const auto it = doc.find(key);
    return it != doc.end() && it->is_array() ? it->size() : 0;
  };
  if (count("obstacles") > limits.max_obstacles) {
    errors.push_back({"/obstacles", std::to_string(count("obstacles")) + " obstacles: at most " +
                                        std::to_string(limits.max_obstacles) +
                                        " obstacles per request (--max-obstacles)"});
  }
  if (count("starts") > limits.max_starts) {
    errors.push_back({"/starts", std::to_string(count("starts")) + " starts: at most " +
                                     std::to_string(limits.max_starts) +
                                     " starts per request (--max-starts)"});
  }
  return errors;
}

std::vector<FieldError> HttpServer::Impl::LimitErrors(const Scenario& scenario) const {
  // Checked on the decoded scenario, so a default the request left out counts as well.
  const ServerLimits& limits = server.options_.limits;
  const AlgorithmParams& algorithm = scenario.params.algorithm;
  std::vector<FieldError> errors;
  if (scenario.obstacles.size() > limits.max_obstacles) {
    errors.push_back({"/obstacles", "at most " + std::to_string(limits.max_obstacles) +
                                        " obstacles per request (--max-obstacles)"});
  }
  if (scenario.starts.size() > limits.max_starts) {
    errors.push_back({"/starts", "at most " + std::to_string(limits.max_starts) +
                                     " starts per request (--max-starts)"});
  }
  if (algorithm.horizon > limits.max_horizon) {
    errors.push_back({"/params/algorithm/horizon",
                      "horizon " + FormatNumber(algorithm.horizon) + " s: at most " +
                          FormatNumber(limits.max_horizon) + " s per request (--max-horizon)"});
  }
  if (algorithm.max_iterations > limits.max_iterations) {
    errors.push_back({"/params/algorithm/max_iterations",
                      std::to_string(algorithm.max_iterations) + " iterations: at most " +
                          std::to_string(limits.max_iterations) +
                          " iterations per request (--max-iterations)"});
  }
  if (algorithm.restarts > limits.max_restarts) {
    errors.push_back({"/params/algorithm/restarts", std::to_string(algorithm.restarts) +
                                                        " restarts: at most " +
                                                        std::to_string(limits.max_restarts) +
                                                        " restarts per request (--max-restarts)"});
  }
  return errors;
}

std::optional<Json> HttpServer::Impl::ReadJsonBody(const httplib::Request& req,
                                                   httplib::Response& res,
                                                   const char* route) const {
  if (!IsJsonMediaType(req.get_header_value("Content-Type"))) {
    const std::string got = req.has_header("Content-Type")
                                ? "\"" + req.get_header_value("Content-Type") + "\""
                                : "no Content-Type";
    SendProblem(res, {415,
                      "unsupported-media-type",
                      "",
                      std::string("POST ") + route + " takes application/json, got " + got,
                      {}});
    return std::nullopt;
  }
  try {
    return codec::ParseJson(req.body);
  } catch (const ScenarioError& e) {
    SendProblem(res, {400, "invalid-json", "", e.what(), e.errors()});
    return std::nullopt;
  }
}

void HttpServer::Impl::Synthesize(const httplib::Request& req, httplib::Response& res) const {
  const std::optional<Json> body = ReadJsonBody(req, res, "/api/v1/synthesize");
  if (!body) return;
  const Json& doc = *body;
  if (auto errors = RawLimitErrors(doc); !errors.empty()) {
    SendProblem(res, {422, "limit-exceeded", "", errors.front().message, std::move(errors)});
    return;
  }
  Scenario scenario;
  try {
    scenario = codec::ScenarioFromJson(doc);
  } catch (const ScenarioError& e) {
    SendProblem(res, {422, "invalid-scenario", "", e.what(), e.errors()});
    return;
  } catch (const std::invalid_argument& e) {
    // The codec names fields itself; this is a net for a check it forwards unnamed.
    SendProblem(res, {422, "invalid-scenario", "", e.what(), {{"", e.what()}}});
    return;
  } catch (const Json::exception& e) {
    SendProblem(res, {422, "invalid-scenario", "", e.what(), {{"", e.what()}}});
    return;
  }
  if (auto errors = LimitErrors(scenario); !errors.empty()) {
    SendProblem(res, {422, "limit-exceeded", "", errors.front().message, std::move(errors)});
    return;
  }

  const ServerLimits& limits = server.options_.limits;
  // The cancel flag is the server's own: Stop() ends a running synthesis early instead of
  // waiting out its budget, and the request still gets its partial answer.
  const StopCondition stop(Clock::now() + limits.budget, &server.stopping_);
  SynthesisResult result;
  try {
    result = funnelras::Synthesize(scenario, SynthesisOptions{}, stop);
  } catch (const ScenarioError& e) {
    SendProblem(res, {422, "invalid-scenario", "", e.what(), e.errors()});
    return;
  }
  if (result.stopped) {
    result.warnings.push_back(
        server.stopping_.load()
            ? std::string("stopped early: the server is shutting down; runs marked stopped are "
                          "partial")
            : "stopped after the wall-clock budget of " + std::to_string(limits.budget.count()) +
                  " ms per request (--budget-ms); runs marked stopped are partial");
  }
  SendJson(res, codec::ResultToJson(scenario, result));
}

#ifdef FUNNELRAS_HAVE_RENDER

render::Renderer* HttpServer::Impl::SharedRenderer(std::string* why) const {
  // One GL context for the server, created on the first snapshot; the renderer serialises
  // its calls (a context is current on one thread at a time). A failure is remembered: the
  // libraries will not appear while the server runs.
  std::lock_guard<std::mutex> lock(renderer_mutex);
  if (!shared_renderer && renderer_error.empty()) {
    try {
      shared_renderer = std::make_unique<render::Renderer>(render::GlBackend::kAuto);
    } catch (const render::RenderError& e) {
      renderer_error = e.what();
    }
  }
  *why = renderer_error;
  return shared_renderer.get();
}

void HttpServer::Impl::Snapshot(const httplib::Request& req, httplib::Response& res) const {
  const std::optional<Json> body = ReadJsonBody(req, res, "/api/v1/snapshot");
  if (!body) return;
  const Json& doc = *body;
  const bool wrapped = doc.is_object() && doc.contains("scenario");
  const std::string scenario_at = wrapped ? "/scenario" : "";
  auto prefixed = [&scenario_at](std::vector<FieldError> errors) {
    for (auto& error : errors) error.pointer = scenario_at + error.pointer;
    return errors;
  };
  if (auto errors = RawLimitErrors(wrapped ? doc["scenario"] : doc); !errors.empty()) {
    SendProblem(res, {422, "limit-exceeded", "", errors.front().message,
                      prefixed(std::move(errors))});
    return;
  }
  snapshot::Request request;
  try {
    request = snapshot::DecodeRequest(doc);
  } catch (const ScenarioError& e) {
    // Options alone wrong (a size over 4096, say): the problem says so; otherwise the
    // scenario or the result is.
    const bool options_only =
        std::all_of(e.errors().begin(), e.errors().end(),
                    [](const FieldError& f) { return f.pointer.rfind("/options", 0) == 0; });
    SendProblem(res, {422, options_only ? "invalid-options" : "invalid-scenario", "", e.what(),
                      e.errors()});
    return;
  } catch (const std::invalid_argument& e) {
    SendProblem(res, {422, "invalid-scenario", "", e.what(), {{"", e.what()}}});
    return;
  } catch (const Json::exception& e) {
    SendProblem(res, {422, "invalid-scenario", "", e.what(), {{"", e.what()}}});
    return;
  }
  if (!request.result) {
    if (auto errors = LimitErrors(request.scenario); !errors.empty()) {
      SendProblem(res, {422, "limit-exceeded", "", errors.front().message,
                        prefixed(std::move(errors))});
      return;
    }
    const StopCondition stop(Clock::now() + server.options_.limits.budget, &server.stopping_);
    try {
      request.result = funnelras::Synthesize(request.scenario, SynthesisOptions{}, stop);
    } catch (const ScenarioError& e) {
      SendProblem(res, {422, "invalid-scenario", "", e.what(), prefixed(e.errors())});
      return;
    }
  }
  std::string why;
  render::Renderer* renderer = SharedRenderer(&why);
  if (renderer == nullptr) {
    SendProblem(res, {503, "renderer-unavailable", "Renderer unavailable",
                      "this server cannot create an off-screen OpenGL context: " + why, {}});
    return;
  }
  std::vector<std::uint8_t> png;
  try {
    png = render::EncodePng(renderer->Render(request.scenario, *request.result, request.options));
  } catch (const ScenarioError& e) {
    SendProblem(res, {422, "invalid-options", "", e.what(), e.errors()});
    return;
  } catch (const render::RenderError& e) {
    SendProblem(res, {500, "render-failed", "", std::string("rendering failed: ") + e.what(), {}});
    return;
  }
  res.status = 200;
  res.set_content(std::string(png.begin(), png.end()), "image/png");
}

#else

void HttpServer::Impl::Snapshot(const httplib::Request&, httplib::Response& res) const {
  // This build has no off-screen renderer (FUNNELRAS_BUILD_RENDER=OFF).
  SendProblem(res, {501,
                    "renderer-not-built",
                    "Renderer not built",
                    "renderer not built: this server has no off-screen renderer, so POST "
                    "/api/v1/snapshot cannot draw a PNG",
                    {}});
}

#endif

void HttpServer::Impl::Root(httplib::Response& res) const {
  // Reached only when the static mount found no index.html.
  const fs::path& web = server.options_.web_dir;
  SendProblem(res, {404,
                    "not-found",
                    "",
                    web.empty() ? std::string("no front-end: no web directory (--web DIR)")
                                : "no front-end: " + (web / "index.html").string() +
                                      " not found (--web DIR)",
                    {}});
}

httplib::Server::HandlerResponse HttpServer::Impl::OnError(const httplib::Request& req,
                                                           httplib::Response& res) const {
  // Handlers answer their own errors in problem+json; this catches what cpp-httplib answers
  // by itself (no route, body too large, a malformed request) and puts it in the same shape.
  if (res.get_header_value("Content-Type") == kProblemJson) {
    return httplib::Server::HandlerResponse::Unhandled;
  }
  const std::string where = req.method + " " + req.path;
  // cpp-httplib reports a method with no handler for the path as 404 (or 400 for methods
  // it has no table for); a path we do route is a 405 with the methods it takes.
  if ((res.status == 404 || res.status == 400) && !req.path.empty() && IsHttpMethod(req.method)) {
    const auto allowed = AllowedMethods(req.path);
    if (!allowed.empty() &&
        std::find(allowed.begin(), allowed.end(), req.method) == allowed.end()) {
      std::string allow;
      for (const auto& method : allowed) allow += (allow.empty() ? "" : ", ") + method;
      SendProblem(
          res,
          {405, "method-not-allowed", "", Printable(where) + ": allowed methods are " + allow, {}});
      res.set_header("Allow", allow);
      return httplib::Server::HandlerResponse::Handled;
    }
  }
  switch (res.status) {
    case 404:
      SendProblem(res, {404, "not-found", "", "no route for " + Printable(where), {}});
      break;
    case 413: {
      const std::string message = "the request body exceeds the limit of " +
                                  std::to_string(server.options_.limits.max_body_bytes) +
                                  " bytes (--max-body)";
      SendProblem(res, {413, "body-too-large", "", message, {{"", message}}});
      // The rest of the body was never read; the connection cannot carry another request.
      EndConnectionAfter(res);
      break;
    }
    case 400: {
      // cpp-httplib parses a multipart body itself and answers 400 when it is broken; to a
      // route that takes JSON that is the wrong media type whatever the parts hold.
      const auto allowed = AllowedMethods(req.path);
      const std::string type = req.get_header_value("Content-Type");
      if (req.method == "POST" && req.has_header("Content-Type") && !IsJsonMediaType(type) &&
          std::find(allowed.begin(), allowed.end(), "POST") != allowed.end()) {
        SendProblem(res, {415, "unsupported-media-type", "",
                          "POST " + Printable(req.path) + " takes application/json, got \"" +
                              Printable(type) + "\"",
                          {}});
        break;
      }
      SendProblem(res, {400, "bad-request", "", "malformed HTTP request", {}});
      // Where this request ends is unknown, so where the next one would begin is too.
      EndConnectionAfter(res);
      break;
    }
    default:
      SendProblem(res, {res.status,
                        res.status >= 500 ? "internal-error" : "http-error",
                        "",
                        StatusTitle(res.status),
                        {}});
      break;
  }
  return httplib::Server::HandlerResponse::Handled;
}

void HttpServer::Impl::Log(const httplib::Request& req, const httplib::Response& res) {
  std::optional<Clock::time_point> start;
  start.swap(t_request_start);
  if (server.options_.log == nullptr) return;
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
  const std::lock_guard<std::mutex> lock(log_mutex);
  *server.options_.log << line << std::flush;
}

HttpServer::HttpServer(ServerOptions options)
    : options_(std::move(options)),
      server_(std::make_unique<httplib::Server>()),
      impl_(std::make_unique<Impl>(*this)) {
  const ServerLimits& limits = options_.limits;
  if (limits.max_body_bytes == 0 || limits.max_obstacles == 0 || limits.max_starts == 0 ||
      !(limits.max_horizon > 0.0) || limits.max_iterations <= 0 || limits.max_restarts < 0 ||
      limits.budget.count() <= 0) {
    throw std::invalid_argument("HttpServer: every limit must be positive (restarts may be 0)");
  }
  if (options_.threads < 0) throw std::invalid_argument("HttpServer: threads must be >= 0");
  if (options_.read_timeout.count() <= 0 || options_.write_timeout.count() <= 0) {
    throw std::invalid_argument("HttpServer: read and write timeouts must be positive");
  }
  const int hardware = static_cast<int>(std::thread::hardware_concurrency());
  threads_ = std::max(2, options_.threads > 0 ? options_.threads : hardware);
  openapi_ = BuildOpenApi(options_.limits);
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

  // Browsers insist on exact types for ES modules; charset because the UI writes ρ, ψ, κ.
  const std::pair<const char*, const char*> kTypes[] = {
      {"html", "text/html; charset=utf-8"},
      {"htm", "text/html; charset=utf-8"},
      {"js", "text/javascript; charset=utf-8"},
      {"mjs", "text/javascript; charset=utf-8"},
      {"css", "text/css; charset=utf-8"},
      {"json", "application/json"},
      {"map", "application/json"},
      {"png", "image/png"},
      {"svg", "image/svg+xml"},
      {"ico", "image/x-icon"},
      {"wasm", "application/wasm"},
      {"txt", "text/plain; charset=utf-8"},
      {"woff2", "font/woff2"},
  };
  for (const auto& [extension, type] : kTypes) {
    http.set_file_extension_and_mimetype_mapping(extension, type);
  }
  std::error_code ec;
  if (!options_.web_dir.empty() && fs::is_directory(options_.web_dir, ec)) {
    // cpp-httplib rejects paths with ".." after decoding, so nothing outside web_dir is served.
    http.set_mount_point("/", options_.web_dir.string(), {{"Cache-Control", "no-cache"}});
  }

  Impl& impl = *impl_;
  http.set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    t_request_start = Clock::now();
    if (const auto problem = RefusedRequest(req)) {
      SendProblem(res, *problem);
      // The body (if any) is unread: this connection cannot carry another request.
      EndConnectionAfter(res);
      return httplib::Server::HandlerResponse::Handled;
    }
    // Debian's libcpp-httplib compresses with Brotli at quality 11 whenever a client accepts
    // "br": ~0.75 s for one paper-fig result (510 kB) and ~2.8 s for three.js, on every request
    // a browser makes. Hide "br" so such clients get gzip (~30 ms for the same result). The
    // Request object is the server's own non-const local, so writing its headers is defined.
    auto& headers = const_cast<httplib::Request&>(req).headers;
    const auto range = headers.equal_range("Accept-Encoding");
    for (auto it = range.first; it != range.second; ++it) {
      std::string& value = it->second;
      for (auto pos = value.find("br"); pos != std::string::npos; pos = value.find("br", pos)) {
        value.replace(pos, 2, "xx");
      }
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  http.set_error_handler(httplib::Server::HandlerWithResponse(
      [&impl](const httplib::Request& req, httplib::Response& res) {
        return impl.OnError(req, res);
      }));
  http.set_exception_handler([](const httplib::Request&, httplib::Response& res,
                                std::exception_ptr error) {
    try {
      if (error) std::rethrow_exception(error);
      SendProblem(res, {500, "internal-error", "", "internal error", {}});
    } catch (const std::exception& e) {
      SendProblem(res, {500, "internal-error", "", std::string("internal error: ") + e.what(), {}});
    } catch (...) {
      SendProblem(res, {500, "internal-error", "", "internal error", {}});
    }
  });
  http.set_logger(
      [&impl](const httplib::Request& req, const httplib::Response& res) { impl.Log(req, res); });

  impl.Add("GET", "/",
           [&impl](const httplib::Request&, httplib::Response& res) { impl.Root(res); });
  impl.Add("GET", "/api/v1/health",
           [&impl](const httplib::Request&, httplib::Response& res) { impl.Health(res); });
  impl.Add("GET", "/api/v1/openapi.json",
           [this](const httplib::Request&, httplib::Response& res) { SendJson(res, openapi_); });
  impl.Add("GET", "/api/v1/models", [](const httplib::Request&, httplib::Response& res) {
    SendJson(res, codec::ModelsToJson());
  });
  impl.Add("GET", "/api/v1/examples",
           [&impl](const httplib::Request&, httplib::Response& res) { impl.ListExamples(res); });
  impl.Add(
      "GET", "/api/v1/examples/{name}",
      [&impl](const httplib::Request& req, httplib::Response& res) { impl.GetExample(req, res); });
  impl.Add(
      "POST", "/api/v1/synthesize",
      [&impl](const httplib::Request& req, httplib::Response& res) { impl.Synthesize(req, res); });
  impl.Add("POST", "/api/v1/snapshot",
           [&impl](const httplib::Request& req, httplib::Response& res) {
             impl.Snapshot(req, res);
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

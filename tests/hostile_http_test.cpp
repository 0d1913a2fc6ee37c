// The real server against a catalogue of hostile requests, sent byte for byte over raw
// sockets: malformed JSON, wrong types at every field, wrong media types, oversized and lying
// bodies, chunked junk, broken request lines and headers, huge URLs and headers, wrong
// methods, traversal on the static files, slow and vanishing clients. Each entry names the
// answer it must get (status, problem type, the field's JSON pointer); good requests are
// checked after every entry and keep running on a thread of their own throughout, so a
// hostile request that wedges a worker, corrupts state or kills the process shows up.

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdint>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "funnelras/codec.h"
#include "funnelras/http_server.h"
#include "funnelras/synthesize.h"
#include "server_util.h"

namespace funnelras {
namespace {

namespace fs = std::filesystem;
using http_test::ConnectLoopback;
using http_test::kSentinel;
using http_test::PaperFig;
using http_test::RawStatus;
using http_test::ReadResponse;
using http_test::ReadText;
using http_test::RunningServer;
using http_test::WebTree;
using http_test::WithoutTiming;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr std::size_t kMaxBody = 64 * 1024;
// Short, so the slow-client entries take a few seconds; gaps are several times longer.
constexpr milliseconds kReadTimeout{1000};
constexpr milliseconds kSlowGap{2500};
// The longest any entry may wait for its answer: well past every timeout in play.
constexpr milliseconds kAnswerWait{8000};
constexpr const char* kProblemJson = "application/problem+json";

// ---- Raw requests ----

std::string Request(const std::string& method, const std::string& target,
                    const std::vector<std::string>& headers, const std::string& body) {
  std::string bytes = method;
  bytes.append(" ").append(target).append(" HTTP/1.1\r\nHost: localhost\r\n");
  for (const auto& header : headers) bytes.append(header).append("\r\n");
  bytes.append("\r\n").append(body);
  return bytes;
}

// A POST with a truthful Content-Length (unless the headers give one) and Connection: close.
std::string Post(const std::string& body, const std::string& content_type = "application/json",
                 std::vector<std::string> extra = {},
                 const std::string& target = "/api/v1/synthesize") {
  std::vector<std::string> headers = {"Connection: close"};
  if (!content_type.empty()) headers.push_back("Content-Type: " + content_type);
  const bool has_length = std::any_of(extra.begin(), extra.end(), [](const std::string& h) {
    return h.rfind("Content-Length:", 0) == 0 || h.rfind("Transfer-Encoding:", 0) == 0;
  });
  if (!has_length)
    headers.push_back(std::string("Content-Length: ").append(std::to_string(body.size())));
  headers.insert(headers.end(), extra.begin(), extra.end());
  return Request("POST", target, headers, body);
}

std::string Get(const std::string& target, const std::string& method = "GET") {
  return Request(method, target, {"Connection: close"}, "");
}

std::string PaperText() { return PaperFig().dump(); }

// paper-fig with one value replaced by raw text (what a JSON library would never write).
std::string PaperWith(const std::string& from, const std::string& to) {
  std::string text = PaperText();
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("PaperWith: no " + from);
  return text.replace(at, from.size(), to);
}

std::string PaperEdited(const std::function<void(Json&)>& edit) {
  Json scenario = PaperFig();
  edit(scenario);
  return scenario.dump();
}

// A value set at a JSON pointer in paper-fig.
std::string PaperAt(const std::string& pointer, const Json& value) {
  return PaperEdited([&](Json& s) { s[Json::json_pointer(pointer)] = value; });
}

std::string Chunked(const std::string& chunks) {
  return Request(
      "POST", "/api/v1/synthesize",
      {"Connection: close", "Content-Type: application/json", "Transfer-Encoding: chunked"},
      chunks);
}

// ---- The catalogue ----

enum class Delivery {
  kWhole,           // send everything, read the answer
  kWholeHalfClose,  // send everything, shut the write side, read the answer
  kDrip,            // one byte at a time, `gap` apart, then read the answer
  kAbandon,         // send, close without reading: no answer expected
  kReset,           // send, close with RST: no answer expected
  kPipeline,        // send everything, read until the server closes, count the answers
};

struct Hostile {
  std::string category;
  std::string name;
  std::string bytes;
  int status;                          // -1: the server closes without an answer
  std::string type = "";               // problem type after urn:funnelras:problem: ("" any)
  std::optional<std::string> pointer;  // an error must carry it (nullopt: not checked)
  std::string allow = "";              // the Allow header a 405 must carry
  Delivery delivery = Delivery::kWhole;
  milliseconds gap{0};        // kDrip
  int responses = 1;          // kPipeline: at least this many answers
  std::size_t drip_from = 0;  // kDrip: the bytes before this go at once;
                              // kPipeline: the rest goes `gap` later
  int max_responses = 0;      // kPipeline: at most (0: exactly `responses`)
};

Hostile Json400(std::string name, const std::string& body,
                std::optional<std::string> pointer = "") {
  return {"malformed JSON", std::move(name), Post(body), 400, "invalid-json", std::move(pointer)};
}

Hostile Field422(std::string name, const std::string& pointer, const Json& value) {
  return {"wrong type", std::move(name),    Post(PaperAt(pointer, value)),
          422,          "invalid-scenario", pointer};
}

// Nothing outside the web directory, and a path that names nothing is a 404 however spelled.
Hostile Traversal(std::string name, const std::string& target) {
  return {"traversal", std::move(name), Get(target), 404, "not-found", std::nullopt};
}

Hostile NotAllowed(const std::string& method, const std::string& target, std::string allow,
                   const std::string& body = "") {
  std::vector<std::string> headers = {"Connection: close"};
  if (!body.empty()) {
    headers.push_back("Content-Type: application/json");
    headers.push_back(std::string("Content-Length: ").append(std::to_string(body.size())));
  }
  return {"method",
          method + " " + target,
          Request(method, target, headers, body),
          405,
          "method-not-allowed",
          std::nullopt,
          std::move(allow)};
}

std::vector<Hostile> Catalogue() {
  std::vector<Hostile> c;
  const std::string paper = PaperText();

  // -- Malformed JSON: 400 invalid-json, the error at the document ("") or the bad value.
  c.push_back(Json400("truncated", paper.substr(0, paper.size() / 2)));
  c.push_back(Json400("truncated in a string", paper.substr(0, paper.find("paper-fig") + 4)));
  c.push_back(Json400("trailing garbage", paper + " garbage"));
  c.push_back(Json400("two documents", paper + paper));
  c.push_back(Json400("empty body", ""));
  c.push_back(Json400("whitespace only", " \r\n\t "));
  c.push_back(Json400("bad UTF-8 in a string", PaperWith("paper-fig", "paper\xff\xfe")));
  c.push_back(Json400("overlong UTF-8", PaperWith("paper-fig", "paper\xc0\xaf")));
  c.push_back(Json400("truncated UTF-8 sequence", PaperWith("paper-fig", "paper\xe2\x82")));
  c.push_back(Json400("lone surrogate escape", PaperWith("paper-fig", "paper\\ud800")));
  c.push_back(Json400("control character in a string", PaperWith("paper-fig", "paper\x01")));
  c.push_back(Json400("NaN literal", PaperWith("\"rho0\":1.0", "\"rho0\":NaN")));
  c.push_back(Json400("Infinity literal", PaperWith("\"horizon\":20.0", "\"horizon\":Infinity")));
  c.push_back(Json400("-Infinity literal", PaperWith("\"gain\":1.0", "\"gain\":-Infinity")));
  c.push_back(Json400("single quotes", PaperWith("\"paper-fig\"", "'paper-fig'")));
  c.push_back(Json400("comment", PaperWith("\"gain\":1.0", "\"gain\":/* hi */1.0")));
  c.push_back(Json400("trailing comma", PaperWith("\"gain\":1.0", "\"gain\":1.0,")));
  c.push_back(Json400("leading zero", PaperWith("\"seed\":1", "\"seed\":01")));
  c.push_back(Json400("hex number", PaperWith("\"seed\":1", "\"seed\":0x1")));
  c.push_back(Json400("NUL byte", PaperWith("\"gain\":1.0", std::string("\"gain\":1.0\0", 11))));
  std::string depth_64;  // the pointer of the first array too deep
  for (int k = 0; k < 64; ++k) depth_64 += "/0";
  c.push_back(Json400("nesting 65 deep", std::string(65, '[') + std::string(65, ']'), depth_64));
  c.push_back(Json400("nesting 50000 deep", std::string(50000, '['), depth_64));
  c.push_back(
      Json400("deep object under a field",
              PaperWith("\"gain\":1.0", "\"gain\":" + std::string(70, '[') + std::string(70, ']')),
              std::nullopt));
  c.push_back(Json400("duplicate top-level key", R"({"name": "a", "name": "b"})", "/name"));
  c.push_back(Json400("duplicate nested key",
                      PaperWith("\"rho0\":1.0", "\"rho0\":1.0,\"rho0\":2.0"),
                      "/params/funnel/rho0"));

  // -- Numbers JSON allows but a double cannot hold: the field named. Past a double's
  // range the parser stops (400); in range but not a valid value the scenario does (422).
  for (const auto& [name, from, to, status, pointer] :
       std::vector<std::tuple<std::string, std::string, std::string, int, std::string>>{
           {"1e999", "\"rho0\":1.0", "\"rho0\":1e999", 400, "/params/funnel/rho0"},
           {"-1e999", "\"horizon\":20.0", "\"horizon\":-1e999", 400, "/params/algorithm/horizon"},
           {"1e999 in an array", "[1.5,0.0]", "[1e999,0.0]", 400, "/obstacles/0/lower/0"},
           {"400-digit integer", "\"max_iterations\":50",
            "\"max_iterations\":1" + std::string(400, '0'), 400,
            "/params/algorithm/max_iterations"},
           {"2^64 seed", "\"seed\":1", "\"seed\":18446744073709551616", 422,
            "/params/algorithm/seed"},
           {"1e-999 radius", "\"radius\":0.35", "\"radius\":1e-999", 422, "/obstacles/2/radius"},
       }) {
    c.push_back({"huge number", name, Post(PaperWith(from, to)), status,
                 status == 400 ? "invalid-json" : "invalid-scenario", pointer});
  }

  // -- Not a scenario: 422 naming the field.
  c.push_back({"wrong type", "null document", Post("null"), 422, "invalid-scenario", ""});
  c.push_back({"wrong type", "array document", Post("[1,2]"), 422, "invalid-scenario", ""});
  c.push_back({"wrong type", "unknown top-level field",
               Post(PaperEdited([](Json& s) { s["colour"] = "red"; })), 422, "invalid-scenario",
               "/colour"});
  c.push_back({"wrong type", "unknown nested field",
               Post(PaperEdited([](Json& s) { s["params"]["algorithm"]["strategyx"] = 1; })), 422,
               "invalid-scenario", "/params/algorithm/strategyx"});
  c.push_back({"wrong type", "unknown obstacle field",
               Post(PaperEdited([](Json& s) { s["obstacles"][1]["colour"] = 1; })), 422,
               "invalid-scenario", "/obstacles/1/colour"});
  c.push_back(Field422("format a number", "/format", 1));
  c.push_back(Field422("name an array", "/name", Json::array()));
  c.push_back(Field422("model a string", "/model", "omnidirectional"));
  c.push_back(Field422("model kind a number", "/model/kind", 7));
  c.push_back(Field422("state space an array", "/state_space", Json::array()));
  c.push_back(Field422("lower a string", "/state_space/lower", "zero"));
  c.push_back(Field422("upper component a string", "/state_space/upper/1", "5"));
  c.push_back(Field422("target upper an object", "/target/upper", Json::object()));
  c.push_back(Field422("target eta a string", "/target/eta", "centre"));
  c.push_back(Field422("obstacles an object", "/obstacles", Json::object()));
  c.push_back(Field422("obstacle a number", "/obstacles/0", 3));
  c.push_back(Field422("obstacle id a number", "/obstacles/1/id", 5));
  c.push_back(Field422("obstacle shape null", "/obstacles/1/shape", nullptr));
  c.push_back(Field422("box lower component null", "/obstacles/0/lower/1", nullptr));
  c.push_back(Field422("ball radius a string", "/obstacles/2/radius", "big"));
  c.push_back(Field422("ball center a number", "/obstacles/2/center", 3.9));
  c.push_back(Field422("starts an object", "/starts", Json::object()));
  c.push_back(Field422("start a string", "/starts/1", "start"));
  c.push_back(Field422("start component a bool", "/starts/0/2", true));
  c.push_back(Field422("params an array", "/params", Json::array()));
  c.push_back(Field422("funnel an array", "/params/funnel", Json::array()));
  c.push_back(Field422("rho0 a string", "/params/funnel/rho0", "1"));
  c.push_back(Field422("gain null", "/params/controller/gain", nullptr));
  c.push_back(Field422("smoothness an object", "/params/circumvent/smoothness", Json::object()));
  c.push_back(Field422("mu an array", "/params/adaptation/mu", Json::array({0.1})));
  c.push_back(Field422("nu a bool", "/params/smooth_max/nu", false));
  c.push_back(Field422("strategy a number", "/params/algorithm/strategy", 3));
  c.push_back(Field422("max_iterations a string", "/params/algorithm/max_iterations", "50"));
  c.push_back(Field422("restarts fractional", "/params/algorithm/restarts", 1.5));
  c.push_back(Field422("seed negative", "/params/algorithm/seed", -1));
  c.push_back(Field422("horizon a string", "/params/algorithm/horizon", "20"));

  // -- Media type: 415.
  const auto media = [&](std::string name, const std::string& type) {
    c.push_back({"content type", std::move(name), Post(paper, type), 415, "unsupported-media-type",
                 std::nullopt});
  };
  media("no Content-Type", "");
  media("text/plain", "text/plain");
  media("form encoded", "application/x-www-form-urlencoded");
  media("multipart", "multipart/form-data; boundary=xyz");
  media("JSON-ish type", "application/json-patch+json");
  media("empty Content-Type", " ");

  // -- Body size and Content-Length: 413 over the limit (at once, the body never read),
  // 400 for a length that is not a length or does not match the body.
  c.push_back({"body size", "body over the limit", Post(std::string(kMaxBody + 1, ' ')), 413,
               "body-too-large", ""});
  c.push_back({"body size", "declared 1 GiB, nothing sent",
               Post("", "application/json", {"Content-Length: 1073741824"}), 413, "body-too-large",
               ""});
  // cpp-httplib 0.11.4 reads a chunked body of any size: the server takes only bodies with
  // a Content-Length (411), so --max-body binds every body.
  c.push_back({"body size", "chunked over the limit",
               Chunked("10000\r\n" + std::string(0x10000, ' ') + "\r\n10000\r\n" +
                       std::string(0x10000, ' ') + "\r\n0\r\n\r\n"),
               411, "length-required", std::nullopt});
  c.push_back({"body size", "chunked within the limit", Chunked("2\r\n{}\r\n0\r\n\r\n"), 411,
               "length-required", std::nullopt});
  c.push_back({"Content-Length", "Content-Length -1",
               Post(paper, "application/json", {"Content-Length: -1"}), 400, "bad-request",
               std::nullopt});
  c.push_back({"Content-Length", "Content-Length not a number",
               Post(paper, "application/json", {"Content-Length: abc"}), 400, "bad-request",
               std::nullopt});
  c.push_back({"Content-Length", "Content-Length 2^64",
               Post(paper, "application/json", {"Content-Length: 18446744073709551616"}), 400,
               "bad-request", std::nullopt});
  c.push_back({"Content-Length", "two different Content-Lengths",
               Post(paper, "application/json",
                    {std::string("Content-Length: ").append(std::to_string(paper.size())),
                     "Content-Length: 5"}),
               400, "bad-request", std::nullopt});
  c.push_back({"Content-Length", "Content-Length and Transfer-Encoding",
               Post("5\r\n{\"a\":\r\n0\r\n\r\n", "application/json",
                    {"Content-Length: 3", "Transfer-Encoding: chunked"}),
               411, "length-required", std::nullopt});
  c.push_back({"Content-Length", "Content-Length shorter than the body",
               Post(paper, "application/json", {"Content-Length: 10"}), 400, "invalid-json", ""});
  // The body ends early: cpp-httplib closes without an answer (nobody is left to read it).
  c.push_back({"Content-Length", "Content-Length longer, client half-closes",
               Post(paper, "application/json",
                    {std::string("Content-Length: ").append(std::to_string(paper.size() + 100))}),
               -1, "", std::nullopt, "", Delivery::kWholeHalfClose});
  // A whole request, then the client shuts its write side (as `curl --no-keepalive` may, or
  // a script that is done sending): cpp-httplib 0.11.4 checks that the socket is alive
  // before it writes, by a peek that reads the half-close as a close, and drops the answer
  // (its log still says 200). A library limit, pinned here: clients must keep both ways open.
  c.push_back({"Content-Length", "whole request, then the client half-closes", Post(paper), -1,
               "", std::nullopt, "", Delivery::kWholeHalfClose});
  c.push_back({"Content-Length", "Content-Length longer, client waits",
               Post(paper, "application/json",
                    {std::string("Content-Length: ").append(std::to_string(paper.size() + 100))}),
               400, "bad-request", std::nullopt});

  // -- Chunked junk: 411 before any of it is read.
  c.push_back({"chunked", "chunk size not hex", Chunked("zz\r\n{}\r\n0\r\n\r\n"), 411,
               "length-required", std::nullopt});
  c.push_back({"chunked", "chunk size overflows", Chunked("fffffffffffffffffff\r\n{}\r\n0\r\n\r\n"),
               411, "length-required", std::nullopt});
  c.push_back({"chunked", "chunk longer than its size", Chunked("2\r\n{}}}}}\r\n0\r\n\r\n"), 411,
               "length-required", std::nullopt});
  c.push_back({"chunked", "no last chunk, client waits", Chunked("2\r\n{}\r\n"), 411,
               "length-required", std::nullopt});
  c.push_back({"chunked", "negative chunk size", Chunked("-2\r\n{}\r\n0\r\n\r\n"), 411,
               "length-required", std::nullopt});
  c.push_back(
      {"chunked", "unknown transfer coding",
       Request("POST", "/api/v1/synthesize",
               {"Connection: close", "Content-Type: application/json", "Transfer-Encoding: gzip"},
               paper),
       411, "length-required", std::nullopt});

  // -- Request lines and headers: 400 (414 for a long target), never an answer to a guess.
  const auto bad_http = [&](std::string name, std::string bytes, int status = 400) {
    c.push_back({"request line/headers", std::move(name), std::move(bytes), status,
                 status == 414 ? "http-error" : "bad-request", std::nullopt});
  };
  bad_http("not HTTP", "GARBAGE\r\n\r\n");
  bad_http("method only", "GET\r\n\r\n");
  bad_http("no version", "GET /api/v1/health\r\n\r\n");
  bad_http("HTTP/9.9", "GET /api/v1/health HTTP/9.9\r\nHost: localhost\r\n\r\n");
  bad_http("lowercase method", "get /api/v1/health HTTP/1.1\r\nHost: localhost\r\n\r\n");
  bad_http("unknown method", "BREW /api/v1/health HTTP/1.1\r\nHost: localhost\r\n\r\n");
  bad_http("NUL in the target",
           std::string("GET /api/v1/he\0alth HTTP/1.1\r\nHost: localhost\r\n\r\n", 49));
  // cpp-httplib skips a header line it cannot parse and answers the rest; the line never
  // reaches another field. (RFC 9112 would have a 400; a library limit, not ours to patch.)
  const std::string close = "Connection: close\r\n";
  c.push_back({"request line/headers", "header without a colon (skipped)",
               "GET /api/v1/health HTTP/1.1\r\nHost: localhost\r\n" + close + "NoColonHere\r\n\r\n", 200,
               "", std::nullopt});
  c.push_back({"request line/headers", "space in a header name (skipped)",
               "GET /api/v1/health HTTP/1.1\r\nHost: localhost\r\n" + close + "Bad Name: y\r\n\r\n", 200,
               "", std::nullopt});
  c.push_back({"request line/headers", "folded header (skipped)",
               "GET /api/v1/health HTTP/1.1\r\nHost: localhost\r\n" + close + "X-A: a\r\n  folded\r\n\r\n",
               200, "", std::nullopt});
  bad_http("binary junk", [] {
    std::mt19937 random(7);
    std::string junk;
    for (int k = 0; k < 512; ++k) junk += static_cast<char>(random() % 256);
    return junk + "\r\n\r\n";
  }());
  bad_http("TLS ClientHello", std::string("\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03", 11) +
                                  std::string(64, '\x00') + "\r\n\r\n");
  bad_http("target 9 KB", Get("/" + std::string(9 * 1024, 'a')), 414);
  bad_http("target 200 KB", Get("/api/v1/examples/" + std::string(200 * 1024, 'a')), 414);
  bad_http("header 9 KB",
           Request("GET", "/api/v1/health",
                   {"Connection: close", "X-Big: " + std::string(9 * 1024, 'b')}, ""));
  bad_http("header 200 KB",
           Request("GET", "/api/v1/health",
                   {"Connection: close", "X-Big: " + std::string(200 * 1024, 'b')}, ""));
  c.push_back({"request line/headers", "10000 headers",
               [] {
                 std::vector<std::string> headers = {"Connection: close"};
                 for (int k = 0; k < 10000; ++k)
                   headers.push_back(std::string("X-H").append(std::to_string(k)).append(": v"));
                 return Request("GET", "/api/v1/health", headers, "");
               }(),
               431, "too-many-headers", std::nullopt});

  // -- Methods: 405 with the methods the path takes.
  c.push_back(NotAllowed("GET", "/api/v1/synthesize", "POST"));
  c.push_back(NotAllowed("PUT", "/api/v1/synthesize", "POST", paper));
  c.push_back(NotAllowed("DELETE", "/api/v1/synthesize", "POST"));
  c.push_back(NotAllowed("PATCH", "/api/v1/synthesize", "POST", paper));
  c.push_back(NotAllowed("POST", "/api/v1/health", "GET, HEAD", "{}"));
  c.push_back(NotAllowed("DELETE", "/api/v1/examples/paper-fig", "GET, HEAD"));
  c.push_back(NotAllowed("OPTIONS", "/api/v1/models", "GET, HEAD"));
  c.push_back(NotAllowed("TRACE", "/api/v1/health", "GET, HEAD"));
  c.push_back(NotAllowed("PUT", "/api/v1/snapshot", "POST", paper));

  // -- Static files: nothing outside the web directory, however the path is spelled.
  c.push_back(Traversal("dot-dot", "/../CMakeLists.txt"));
  c.push_back(Traversal("encoded dot-dot", "/%2e%2e/CMakeLists.txt"));
  c.push_back(Traversal("encoded dot-dot and slash", "/%2e%2e%2fCMakeLists.txt"));
  c.push_back(Traversal("double-encoded dot-dot", "/%252e%252e/CMakeLists.txt"));
  c.push_back(
      Traversal("double-encoded slash", "/sub%252f%252e%252e%252f%252e%252e%252fCMakeLists.txt"));
  c.push_back(Traversal("encoded backslash", "/..%5cCMakeLists.txt"));
  c.push_back(Traversal("raw backslash", "/..\\CMakeLists.txt"));
  c.push_back(Traversal("backslashes under sub", "/sub/..\\..\\CMakeLists.txt"));
  // Once served index.html as image/png: the file open stopped at the NUL.
  c.push_back(Traversal("encoded NUL", "/index.html%00.png"));
  c.push_back(Traversal("encoded NUL then dot-dot", "/%00/../CMakeLists.txt"));
  c.push_back(Traversal("overlong UTF-8 dots", "/%c0%ae%c0%ae/CMakeLists.txt"));
  c.push_back(Traversal("dots and slashes", "/./././../CMakeLists.txt"));
  c.push_back(Traversal("doubled slashes", "//..//CMakeLists.txt"));
  c.push_back(Traversal("up from sub", "/sub/%2e%2e/%2e%2e/CMakeLists.txt"));
  c.push_back(Traversal("absolute path", "/etc/passwd"));
  c.push_back(Traversal("example name dot-dot", "/api/v1/examples/..%2f..%2fCMakeLists"));
  c.push_back(Traversal("example name encoded dots", "/api/v1/examples/%2e%2e"));
  c.push_back(Traversal("example name with NUL", "/api/v1/examples/paper-fig%00"));
  c.push_back(Traversal("no leading slash", "../CMakeLists.txt"));

  // -- Slow and vanishing clients.
  const std::string health = Get("/api/v1/health");
  c.push_back({"slow client", "drip within the timeout (served)", health, 200, "", std::nullopt, "",
               Delivery::kDrip, milliseconds(15)});
  c.push_back({"slow client", "headers slower than the read timeout", health, -1, "", std::nullopt,
               "", Delivery::kDrip, kSlowGap});
  c.push_back({"slow client", "body slower than the read timeout", Post(paper), 400, "bad-request",
               std::nullopt, "", Delivery::kDrip, kSlowGap, 1, Post(paper).size() - paper.size()});
  c.push_back({"slow client", "connects and sends nothing", "", -1, "", std::nullopt});
  c.push_back({"vanishing client", "gone mid-headers", health.substr(0, 20), -1, "", std::nullopt,
               "", Delivery::kAbandon});
  c.push_back({"vanishing client", "gone mid-body",
               Post(paper).substr(0, Post(paper).size() - paper.size() / 2), -1, "", std::nullopt,
               "", Delivery::kAbandon});
  c.push_back({"vanishing client", "reset mid-body",
               Post(paper).substr(0, Post(paper).size() - paper.size() / 2), -1, "", std::nullopt,
               "", Delivery::kReset});
  c.push_back({"vanishing client", "gone before the answer", Post(paper), -1, "", std::nullopt, "",
               Delivery::kAbandon});
  c.push_back({"vanishing client", "reset before the answer", Post(paper), -1, "", std::nullopt, "",
               Delivery::kReset});

  // -- Pipelining: a body the server did not read is never taken for a request.
  // cpp-httplib 0.11.4 keeps its read buffer per request, so a second request that arrives
  // in the same read as the first is dropped (the connection then ends at the keep-alive
  // timeout): one or two answers, never a wrong one.
  c.push_back({"pipelining", "two pipelined requests",
               Request("GET", "/api/v1/health", {}, "") + health, 200, "", std::nullopt, "",
               Delivery::kPipeline, milliseconds(0), 1});
  c.back().max_responses = 2;
  const std::string hidden = Request("DELETE", "/api/v1/health", {}, "");
  c.push_back({"pipelining", "request hidden in a refused chunked body",
               Request("POST", "/api/v1/synthesize",
                       {"Content-Type: application/json", "Transfer-Encoding: chunked"}, hidden),
               411, "length-required", std::nullopt, "", Delivery::kPipeline, milliseconds(300), 1,
               Request("POST", "/api/v1/synthesize",
                       {"Content-Type: application/json", "Transfer-Encoding: chunked"}, "")
                   .size()});
  c.push_back({"pipelining", "request hidden behind a bad Content-Length",
               Request("POST", "/api/v1/synthesize",
                       {"Content-Type: application/json", "Content-Length: x"}, hidden),
               400, "bad-request", std::nullopt, "", Delivery::kPipeline, milliseconds(300), 1,
               Request("POST", "/api/v1/synthesize",
                       {"Content-Type: application/json", "Content-Length: x"}, "")
                   .size()});
  c.push_back(
      {"pipelining", "request hidden in a body over the limit",
       Request("POST", "/api/v1/synthesize",
               {"Content-Type: application/json",
                std::string("Content-Length: ").append(std::to_string(kMaxBody + 1))},
               Request("DELETE", "/api/v1/health", {}, "") + std::string(kMaxBody + 1, ' ')),
       413, "body-too-large", "", "", Delivery::kPipeline, milliseconds(0), 1});
  return c;
}

// ---- Checking an answer ----

struct Answer {
  int status = -1;
  std::string head;
  std::string body;
  int responses = 0;
  double seconds = 0;
};

std::string HeaderValue(const std::string& head, const std::string& name) {
  std::string lower_head = head;
  std::string lower_name = "\r\n" + name + ":";
  const auto lower = [](std::string& s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  };
  lower(lower_head);
  lower(lower_name);
  const auto at = lower_head.find(lower_name);
  if (at == std::string::npos) return "";
  const auto begin = head.find_first_not_of(' ', at + lower_name.size());
  const auto end = head.find("\r\n", begin);
  return head.substr(begin, end - begin);
}

int CountResponses(const std::string& stream) {
  int count = 0;
  for (auto at = stream.find("HTTP/1.1 "); at != std::string::npos;
       at = stream.find("HTTP/1.1 ", at + 1)) {
    if (at == 0 || stream.compare(at - 2, 2, "\r\n") == 0 || stream[at - 1] == '}') ++count;
  }
  return count;
}

void SendAll(int fd, const std::string& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return;
    sent += static_cast<std::size_t>(n);
  }
}

// Reads until the peer closes or `wait` passes.
std::string ReadToClose(int fd, milliseconds wait) {
  std::string stream;
  const auto deadline = Clock::now() + wait;
  while (Clock::now() < deadline) {
    std::string part =
        ReadResponse(fd, std::chrono::duration_cast<milliseconds>(deadline - Clock::now()));
    if (part.empty()) break;
    stream += part;
  }
  return stream;
}

Answer Deliver(int port, const Hostile& entry) {
  Answer answer;
  const auto begin = Clock::now();
  const int fd = ConnectLoopback(port);
  if (fd < 0) return answer;
  std::string raw;
  switch (entry.delivery) {
    case Delivery::kWhole:
      SendAll(fd, entry.bytes);
      raw = ReadResponse(fd, kAnswerWait);
      break;
    case Delivery::kWholeHalfClose:
      SendAll(fd, entry.bytes);
      shutdown(fd, SHUT_WR);
      raw = ReadResponse(fd, kAnswerWait);
      break;
    case Delivery::kDrip:
      SendAll(fd, entry.bytes.substr(0, entry.drip_from));
      for (char byte : entry.bytes.substr(entry.drip_from)) {
        if (send(fd, &byte, 1, MSG_NOSIGNAL) != 1) break;
        std::this_thread::sleep_for(entry.gap);
        // Stop dripping once the server has given up on us.
        raw = ReadResponse(fd, milliseconds(1));
        if (!raw.empty()) break;
        char peek;
        if (recv(fd, &peek, 1, MSG_PEEK | MSG_DONTWAIT) == 0) break;
      }
      if (raw.empty()) raw = ReadResponse(fd, kAnswerWait);
      break;
    case Delivery::kAbandon:
      SendAll(fd, entry.bytes);
      break;
    case Delivery::kReset: {
      SendAll(fd, entry.bytes);
      const linger reset{1, 0};
      setsockopt(fd, SOL_SOCKET, SO_LINGER, &reset, sizeof reset);
      break;
    }
    case Delivery::kPipeline:
      if (entry.drip_from > 0) {
        SendAll(fd, entry.bytes.substr(0, entry.drip_from));
        std::this_thread::sleep_for(entry.gap);
        SendAll(fd, entry.bytes.substr(entry.drip_from));
      } else {
        SendAll(fd, entry.bytes);
      }
      raw = ReadToClose(fd, kAnswerWait);
      answer.responses = CountResponses(raw);
      break;
  }
  close(fd);
  answer.seconds = std::chrono::duration<double>(Clock::now() - begin).count();
  answer.status = RawStatus(raw);
  const auto head_end = raw.find("\r\n\r\n");
  answer.head = raw.substr(0, head_end);
  if (head_end != std::string::npos) answer.body = raw.substr(head_end + 4);
  if (entry.delivery != Delivery::kPipeline && !raw.empty()) answer.responses = 1;
  return answer;
}

bool HasPointer(const Json& problem, const std::string& pointer) {
  for (const auto& error : problem.value("errors", Json::array())) {
    if (error.value("pointer", std::string("\x01")) == pointer) return true;
  }
  return false;
}

void ExpectAnswer(const Hostile& entry, const Answer& answer) {
  EXPECT_EQ(answer.head.find(kSentinel), std::string::npos);
  EXPECT_EQ(answer.body.find(kSentinel), std::string::npos);
  const bool expect_answer = entry.status > 0;
  if (entry.delivery == Delivery::kAbandon || entry.delivery == Delivery::kReset) return;
  EXPECT_EQ(answer.status, entry.status) << answer.head << "\n" << answer.body.substr(0, 400);
  EXPECT_LT(answer.status, 500);
  if (entry.delivery == Delivery::kPipeline) {
    EXPECT_GE(answer.responses, entry.responses) << answer.head;
    EXPECT_LE(answer.responses, std::max(entry.responses, entry.max_responses)) << answer.head;
  }
  if (!expect_answer || answer.status != entry.status || entry.status < 400) return;
  EXPECT_EQ(HeaderValue(answer.head, "Content-Type"), kProblemJson) << answer.head;
  const Json problem =
      Json::parse(answer.body.substr(0, answer.body.rfind('}') + 1), nullptr, false);
  ASSERT_TRUE(problem.is_object()) << answer.body.substr(0, 400);
  EXPECT_EQ(problem.value("status", 0), entry.status);
  EXPECT_FALSE(problem.value("detail", std::string()).empty());
  if (!entry.type.empty()) {
    EXPECT_EQ(problem.value("type", std::string()), "urn:funnelras:problem:" + entry.type);
  }
  if (entry.pointer) {
    EXPECT_TRUE(HasPointer(problem, *entry.pointer))
        << "no error at \"" << *entry.pointer << "\": " << problem.dump().substr(0, 400);
  }
  if (!entry.allow.empty()) {
    EXPECT_EQ(HeaderValue(answer.head, "Allow"), entry.allow);
  }
}

// ---- Good requests, in between and throughout ----

// The good requests: GET health and POST synthesize of task1, whose answer must equal the
// engine's in process. Returns what went wrong, or "".
class GoodRequests {
 public:
  explicit GoodRequests(int port) : port_(port) {
    scenario_ = ReadText(fs::path(FUNNELRAS_EXAMPLES_DIR) / "task1.json");
    const Scenario decoded = codec::ScenarioFromJson(Json::parse(scenario_));
    expected_ = WithoutTiming(codec::ResultToJson(decoded, funnelras::Synthesize(decoded)));
  }

  // The health route only: cheap enough to follow every hostile request.
  std::string CheckHealth() const {
    httplib::Client client = Client();
    const auto health = client.Get("/api/v1/health");
    if (!health) return "health: " + httplib::to_string(health.error());
    if (health->status != 200) return "health: HTTP " + std::to_string(health->status);
    const Json body = Json::parse(health->body, nullptr, false);
    if (!body.is_object() || body.value("status", std::string()) != "ok") {
      return "health: " + health->body;
    }
    return "";
  }

  // Health, then a synthesis compared with the engine's answer in process.
  std::string Check() const {
    if (std::string problem = CheckHealth(); !problem.empty()) return problem;
    httplib::Client client = Client();
    const auto synth = client.Post("/api/v1/synthesize", scenario_, "application/json");
    if (!synth) return "synthesize: " + httplib::to_string(synth.error());
    if (synth->status != 200) return "synthesize: HTTP " + std::to_string(synth->status);
    const Json result = Json::parse(synth->body, nullptr, false);
    if (result.is_discarded() || WithoutTiming(result) != expected_) {
      return "synthesize: a different answer: " + synth->body.substr(0, 200);
    }
    return "";
  }

 private:
  httplib::Client Client() const {
    httplib::Client client("127.0.0.1", port_);
    client.set_connection_timeout(5);
    client.set_read_timeout(30);
    client.set_write_timeout(5);
    return client;
  }

  int port_;
  std::string scenario_;
  Json expected_;
};

class HostileServerTest : public ::testing::Test {
 protected:
  static ServerOptions Options(const WebTree& tree) {
    ServerOptions options;
    options.web_dir = tree.web();
    options.examples_dir = FUNNELRAS_EXAMPLES_DIR;
    options.limits.max_body_bytes = kMaxBody;
    options.threads = 4;
    options.read_timeout = kReadTimeout;
    options.write_timeout = milliseconds(2000);
    return options;
  }

  HostileServerTest() : running_(Options(tree_)), good_(running_.port()) {}

  WebTree tree_;
  RunningServer running_;
  GoodRequests good_;
};

TEST_F(HostileServerTest, CatalogueIsAnsweredAndGoodRequestsKeepWorking) {
  const std::vector<Hostile> catalogue = Catalogue();
  ASSERT_GE(catalogue.size(), 40u);
  std::map<std::string, int> per_category;
  for (const auto& entry : catalogue) ++per_category[entry.category];
  std::cout << "[ catalogue] " << catalogue.size() << " hostile requests:";
  for (const auto& [category, count] : per_category)
    std::cout << " " << category << " " << count << ";";
  std::cout << std::endl;
  ASSERT_EQ(good_.Check(), "");

  // Good requests on a thread of their own, all through the catalogue: a synthesis compared
  // with the engine's answer, one after another (a pause between them leaves the catalogue a
  // core: under the sanitizers a synthesis costs a third of a second).
  std::atomic<bool> done{false};
  std::atomic<int> good_answers{0};
  std::mutex failures_mutex;
  std::vector<std::string> failures;
  std::thread background([&] {
    while (!done.load()) {
      const std::string problem = good_.Check();
      if (problem.empty()) {
        good_answers.fetch_add(1);
      } else {
        const std::lock_guard<std::mutex> lock(failures_mutex);
        failures.push_back(problem);
      }
      std::this_thread::sleep_for(milliseconds(100));
    }
  });

  for (const auto& entry : catalogue) {
    SCOPED_TRACE(entry.category + ": " + entry.name);
    const Answer answer = Deliver(running_.port(), entry);
    ExpectAnswer(entry, answer);
    EXPECT_LT(answer.seconds, std::chrono::duration<double>(kAnswerWait).count());
    // the server is up after each one; its answers are checked throughout in the background
    EXPECT_EQ(good_.CheckHealth(), "") << "after this entry";
  }
  done.store(true);
  background.join();
  EXPECT_EQ(good_.Check(), "") << "after the catalogue";
  EXPECT_TRUE(failures.empty()) << failures.size() << " background failures, first: "
                                << (failures.empty() ? "" : failures.front());
  EXPECT_GT(good_answers.load(), 0);
}

// Several slow clients at once, each holding a worker until the read timeout frees it, while
// good requests keep being answered on the workers left.
TEST_F(HostileServerTest, SlowClientsAreTimedOutWhileOthersAreServed) {
  constexpr int kSlow = 2;  // of 4 workers
  std::vector<std::thread> slow;
  std::atomic<int> closed_by_server{0};
  for (int k = 0; k < kSlow; ++k) {
    slow.emplace_back([&] {
      const int fd = ConnectLoopback(running_.port());
      if (fd < 0) return;
      const std::string head = "GET /api/v1/health HTTP/1.1\r\n";
      const auto begin = Clock::now();
      for (char byte : head) {
        if (send(fd, &byte, 1, MSG_NOSIGNAL) != 1) break;
        char peek;
        std::this_thread::sleep_for(kSlowGap);
        if (recv(fd, &peek, 1, MSG_PEEK | MSG_DONTWAIT) == 0) break;
      }
      const std::string rest = ReadResponse(fd, kAnswerWait);
      if (rest.empty() && Clock::now() - begin < kAnswerWait) closed_by_server.fetch_add(1);
      close(fd);
    });
  }
  const auto begin = Clock::now();
  int answered = 0;
  while (Clock::now() - begin < kSlowGap * 2) {
    EXPECT_EQ(good_.Check(), "");
    ++answered;
  }
  for (auto& thread : slow) thread.join();
  EXPECT_EQ(closed_by_server.load(), kSlow);
  EXPECT_GT(answered, 1);
}

}  // namespace
}  // namespace funnelras

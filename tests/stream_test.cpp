// POST /api/v1/synthesize as a stream (Accept: application/x-ndjson): the lines put together are
// the plain answer, each run arrives while the later ones are still being computed (plain and
// gzipped; gzip for a client on this machine only when asked), refusals before the first line are ordinary problems, a client that goes away
// mid-stream stops its synthesis, and the sampling and budget a request asks for in its query. No test
// here measures speed: each waits for an event (a line, the server's load), with bounds far
// beyond it.

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "funnelras/codec.h"
#include "funnelras/http_server.h"
#include "httplib_workarounds.h"
#include "server_util.h"

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

namespace funnelras {
namespace {

namespace fs = std::filesystem;
using http_test::ConnectLoopback;
using http_test::ExamplesOptions;
using http_test::Health;
using http_test::PaperFig;
using http_test::ReadText;
using http_test::RunningServer;
using http_test::WaitFor;
using http_test::WithoutTiming;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

struct Streamed {
  int status = 0;
  std::string content_type, content_encoding;
  std::string body;                // as decoded by the client
  std::vector<std::string> lines;  // without their '\n'
};

// POSTs `body` to `path` asking for the stream, gzipped or not; `on_line` sees each whole line
// as it arrives.
Streamed PostStream(const RunningServer& running, const std::string& path, const std::string& body,
                    bool gzip, const std::function<void(const std::string&)>& on_line = {}) {
  auto client = running.Client();
  httplib::Request req;
  req.method = "POST";
  req.path = path;
  req.set_header("Accept", "application/x-ndjson");
  req.set_header("Accept-Encoding", gzip ? "gzip" : "identity");
  req.set_header("Content-Type", "application/json");
  req.body = body;
  Streamed out;
  std::string pending;
  req.content_receiver = [&](const char* data, std::size_t length, std::uint64_t, std::uint64_t) {
    out.body.append(data, length);
    pending.append(data, length);
    for (std::size_t end; (end = pending.find('\n')) != std::string::npos;) {
      out.lines.push_back(pending.substr(0, end));
      pending.erase(0, end + 1);
      if (on_line) on_line(out.lines.back());
    }
    return true;
  };
  const httplib::Result result = client.send(req);
  if (!result) return out;
  out.status = result->status;
  out.content_type = result->get_header_value("Content-Type");
  out.content_encoding = result->get_header_value("Content-Encoding");
  if (out.body.empty()) out.body = result->body;  // an error answer goes to the body
  return out;
}

httplib::Result PostPlain(const RunningServer& running, const std::string& path,
                          const std::string& body) {
  auto client = running.Client();
  return client.Post(path.c_str(), {{"Accept-Encoding", "identity"}}, body, "application/json");
}

// The result document the lines make: head.result's members, the runs in order, end's members.
Json Rebuilt(const std::vector<std::string>& lines) {
  EXPECT_GE(lines.size(), 2u);
  if (lines.size() < 2) return Json();
  const Json head = Json::parse(lines.front());
  EXPECT_EQ(head["format"], codec::kResultStreamFormat);
  Json result = head["result"];
  result["runs"] = Json::array();
  const std::size_t runs = head["runs"].get<std::size_t>();
  EXPECT_EQ(lines.size(), runs + 2);
  for (std::size_t k = 1; k + 1 < lines.size(); ++k) {
    const Json line = Json::parse(lines[k]);
    EXPECT_EQ(line["index"], k - 1);
    result["runs"].push_back(line["run"]);
  }
  const Json end = Json::parse(lines.back());
  EXPECT_TRUE(end.contains("end")) << lines.back().substr(0, 300);
  for (const auto& [key, value] : end["end"].items()) result[key] = value;
  return result;
}

// The server's options with gzip for this machine's clients, which these tests are.
ServerOptions GzipOptions() {
  ServerOptions options = ExamplesOptions();
  options.gzip_loopback = true;
  return options;
}

TEST(Stream, TheLinesMakeThePlainAnswerForEveryExample) {
  RunningServer running(GzipOptions());
  int streamed = 0;
  for (const auto& entry : fs::directory_iterator(FUNNELRAS_EXAMPLES_DIR)) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().filename().string());
    const std::string scenario = ReadText(entry.path());
    const auto plain = PostPlain(running, "/api/v1/synthesize", scenario);
    ASSERT_TRUE(plain);
    for (const bool gzip : {false, true}) {
      SCOPED_TRACE(gzip ? "gzip" : "identity");
      const Streamed stream = PostStream(running, "/api/v1/synthesize", scenario, gzip);
      ASSERT_EQ(stream.status, plain->status) << stream.body.substr(0, 300);
      if (plain->status != 200) {
        // Refused before the first line: the same problem, as problem+json.
        EXPECT_EQ(stream.content_type, "application/problem+json");
        EXPECT_EQ(Json::parse(stream.body), Json::parse(plain->body));
        continue;
      }
      EXPECT_EQ(stream.content_type, "application/x-ndjson");
      EXPECT_EQ(stream.content_encoding, gzip ? "gzip" : "");
      EXPECT_EQ(WithoutTiming(Rebuilt(stream.lines)), WithoutTiming(Json::parse(plain->body)));
      // Each run is the plain answer's text of it, written by the same encoder.
      for (std::size_t k = 1; k + 1 < stream.lines.size(); ++k) {
        const std::string& line = stream.lines[k];
        const std::string run = line.substr(line.find("\"run\":") + 6, std::string::npos);
        EXPECT_NE(plain->body.find(run.substr(0, run.size() - 1)), std::string::npos) << k;
      }
      ++streamed;
    }
  }
  EXPECT_GE(streamed, 8);  // four examples or more synthesize, each plain and gzipped
}

// paper-fig with its target at (4.25, 4.5) and a first start beside it: the first run succeeds
// at once, the second runs into the budget (the paper's strategy cannot solve it: issue 15)
// and the third is never begun.
std::string FastThenSlow() {
  Json scenario = PaperFig();
  scenario["target"]["lower"] = {4.0, 4.25};
  scenario["target"]["upper"] = {4.5, 4.75};
  scenario["params"]["algorithm"]["strategy"] = "paper";
  // The printed window: the first start is hit before δt, and the clipped window (the default)
  // takes it two iterations and, under ASan, 4 s instead of 0.2 s, past its share of the budget.
  scenario["params"]["circumvent"]["early_window"] = "paper";
  const Json slow = scenario["starts"];
  scenario["starts"] = Json::array({{4.25, 3.9, 0.0}});
  // paper-fig's T1 fails after about 5 s here, T2 takes longer still.
  scenario["starts"].push_back(slow[0]);
  scenario["starts"].push_back(slow[1]);
  return scenario.dump();
}

TEST(Stream, TheFirstRunArrivesWhileTheLastIsStillBeingComputed) {
  ServerOptions options = GzipOptions();
  options.limits.budget = milliseconds(3000);
  RunningServer running(options);
  for (const bool gzip : {false, true}) {
    SCOPED_TRACE(gzip ? "gzip" : "identity");
    Json busy_at_first_run;
    const Streamed stream =
        PostStream(running, "/api/v1/synthesize", FastThenSlow(), gzip, [&](const std::string& line) {
          if (line.rfind("{\"index\":0,", 0) == 0) busy_at_first_run = Health(running)["load"]["cpu"];
        });
    ASSERT_EQ(stream.status, 200) << stream.body.substr(0, 300);
    ASSERT_EQ(stream.lines.size(), 5u);
    // When the first run's line was in, the synthesis still held its CPU slot...
    ASSERT_TRUE(busy_at_first_run.is_object()) << "no line of run 0";
    EXPECT_EQ(busy_at_first_run["busy"], 1) << busy_at_first_run;
    // ...and went on: the two slow starts ran (side by side on the spare slot, or one after
    // the other, each stopped after its share of the time left, the second by the deadline
    // itself), neither left unattempted.
    const Json result = Rebuilt(stream.lines);
    EXPECT_EQ(result["runs"][0]["status"], "success");
    EXPECT_EQ(result["runs"][1]["stopped"], true);
    EXPECT_NE(result["runs"][1]["status"], "not_attempted");
    EXPECT_EQ(result["runs"][2]["stopped"], true);
    EXPECT_NE(result["runs"][2]["status"], "not_attempted");
    EXPECT_EQ(result["stopped"], true);
    bool warned = false;
    for (const auto& warning : result["warnings"]) {
      warned = warned || warning.get<std::string>().find("--budget-ms") != std::string::npos;
    }
    EXPECT_TRUE(warned) << result["warnings"];
  }
}

// Over loopback gzip costs more than it saves: a client on this machine that accepts it gets
// the answer as it is, streamed or plain, unless the server is told otherwise (--gzip-loopback).
TEST(Stream, AClientOnThisMachineGetsGzipOnlyWhenTheServerIsAskedTo) {
  for (const bool asked : {false, true}) {
    SCOPED_TRACE(asked ? "--gzip-loopback" : "default");
    RunningServer running(asked ? GzipOptions() : ExamplesOptions());
    const std::string scenario = PaperFig().dump();
    const Streamed stream = PostStream(running, "/api/v1/synthesize", scenario, /*gzip=*/true);
    ASSERT_EQ(stream.status, 200) << stream.body.substr(0, 300);
    EXPECT_EQ(stream.content_encoding, asked ? "gzip" : "");
    EXPECT_EQ(Rebuilt(stream.lines)["runs"].size(), 3u);
    // A plain answer cpp-httplib would compress itself (the OpenAPI document, 40 kB or more).
    auto client = running.Client();
    const auto plain = client.Get("/api/v1/openapi.json", {{"Accept-Encoding", "gzip, deflate"}});
    ASSERT_TRUE(plain);
    ASSERT_EQ(plain->status, 200);
    EXPECT_GT(plain->body.size(), 40000u);
    EXPECT_EQ(plain->get_header_value("Content-Encoding"), asked ? "gzip" : "");
  }
}

TEST(Stream, LoopbackAddressesAreThoseOfThisMachine) {
  for (const char* address : {"127.0.0.1", "127.8.9.10", "::1", "::ffff:127.0.0.1", "0:0:0:0:0:0:0:1"}) {
    EXPECT_TRUE(http::IsLoopback(address)) << address;
  }
  for (const char* address : {"10.0.0.1", "128.0.0.1", "::ffff:10.0.0.1", "::", "::2", "fe80::1",
                              "", "localhost", "127.0.0.1 ", "127.0.0"}) {
    EXPECT_FALSE(http::IsLoopback(address)) << address;
  }
}

TEST(Stream, RefusalsBeforeTheFirstLineAreProblems) {
  RunningServer running(ExamplesOptions());
  const auto expect_problem = [&](const std::string& path, const std::string& body, int status,
                                  const std::string& says) {
    SCOPED_TRACE(path + " " + body.substr(0, 40));
    const Streamed stream = PostStream(running, path, body, false);
    EXPECT_EQ(stream.status, status) << stream.body.substr(0, 300);
    EXPECT_EQ(stream.content_type, "application/problem+json");
    const Json problem = Json::parse(stream.body);
    EXPECT_EQ(problem["status"], status);
    EXPECT_NE(problem.dump().find(says), std::string::npos) << problem;
  };
  expect_problem("/api/v1/synthesize", "{not json", 400, "invalid-json");
  Json mu = PaperFig();
  mu["params"]["adaptation"]["mu"] = 10;
  expect_problem("/api/v1/synthesize", mu.dump(), 422, "/params/adaptation/mu");
  Json horizon = PaperFig();
  horizon["params"]["algorithm"]["horizon"] = 1000;
  expect_problem("/api/v1/synthesize", horizon.dump(), 422, "--max-horizon");
  expect_problem("/api/v1/synthesize?max_samples=2", PaperFig().dump(), 400, "max_samples");
}

// A page aborting a stale streamed request closes its connection after the first lines: the
// synthesis stops (it would run for minutes within this budget), the slot serves the next.
TEST(Stream, AClientThatGoesAwayMidStreamStopsItsSynthesis) {
  ServerOptions options = ExamplesOptions();
  options.threads = 1;
  options.limits.budget = milliseconds(600000);
  RunningServer running(options);
  Json many = Json::parse(FastThenSlow());
  for (int copy = 0; copy < 3; ++copy) many["starts"].push_back(many["starts"][1]);
  const std::string body = many.dump();
  const int fd = ConnectLoopback(running.port());
  ASSERT_GE(fd, 0);
  const std::string request = "POST /api/v1/synthesize HTTP/1.1\r\nHost: localhost\r\n"
                              "Accept: application/x-ndjson\r\nContent-Type: application/json\r\n"
                              "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
  ASSERT_EQ(send(fd, request.data(), request.size(), MSG_NOSIGNAL),
            static_cast<ssize_t>(request.size()));
  std::string received;
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  while (received.find("{\"index\":0,") == std::string::npos && Clock::now() < deadline) {
    char buffer[16384];
    const ssize_t n = recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    received.append(buffer, static_cast<std::size_t>(n));
  }
  ASSERT_NE(received.find("{\"index\":0,"), std::string::npos) << received.substr(0, 300);
  EXPECT_NE(received.find("Transfer-Encoding: chunked"), std::string::npos);
  EXPECT_EQ(Health(running)["load"]["cpu"]["busy"], 1);
  close(fd);
  EXPECT_TRUE(WaitFor([&] { return Health(running)["load"]["cpu"]["busy"] == 0; },
                      milliseconds(20000)))
      << "the synthesis went on for a client that had gone: " << Health(running)["load"];
  EXPECT_GE(Health(running)["load"]["connections"]["abandoned"].get<int>(), 1);
  const Streamed next = PostStream(running, "/api/v1/synthesize", PaperFig().dump(), true);
  EXPECT_EQ(next.status, 200);
  EXPECT_EQ(next.lines.size(), 5u);
}

// ?budget_ms: a request's own budget, shorter than the server's, cuts the synthesis short and the
// warning names it; a longer one leaves the server's (--budget-ms) in charge, and says so. The
// studio asks for about a second on each edit. Both answers come long before the server's own
// budget (10 minutes) could end them: the bound below waits for the event, it measures nothing.
TEST(Stream, ARequestsOwnBudgetCutsItShortAndIsNamed) {
  ServerOptions options = ExamplesOptions();
  options.limits.budget = milliseconds(600000);
  RunningServer running(options);
  const auto warned = [](const Json& result, const std::string& flag) {
    for (const auto& w : result["warnings"]) {
      if (w.get<std::string>().find(flag) != std::string::npos) return true;
    }
    return false;
  };
  const auto began = Clock::now();
  const auto plain = PostPlain(running, "/api/v1/synthesize?budget_ms=400", FastThenSlow());
  ASSERT_TRUE(plain);
  ASSERT_EQ(plain->status, 200) << plain->body.substr(0, 300);
  const Json cut = Json::parse(plain->body);
  EXPECT_EQ(cut["stopped"], true);
  EXPECT_TRUE(warned(cut, "400 ms this request asked for (budget_ms)")) << cut["warnings"];
  const Streamed stream =
      PostStream(running, "/api/v1/synthesize?budget_ms=400", FastThenSlow(), true);
  ASSERT_EQ(stream.status, 200) << stream.body.substr(0, 300);
  const Json streamed = Rebuilt(stream.lines);
  EXPECT_EQ(streamed["stopped"], true);
  EXPECT_TRUE(warned(streamed, "(budget_ms)")) << streamed["warnings"];
  EXPECT_LT(Clock::now() - began, std::chrono::seconds(120));

  ServerOptions short_options = ExamplesOptions();
  short_options.limits.budget = milliseconds(400);
  RunningServer short_server(short_options);
  const auto longer = PostPlain(short_server, "/api/v1/synthesize?budget_ms=100000", FastThenSlow());
  ASSERT_TRUE(longer);
  ASSERT_EQ(longer->status, 200);
  const Json server_cut = Json::parse(longer->body);
  EXPECT_EQ(server_cut["stopped"], true);
  EXPECT_TRUE(warned(server_cut, "400 ms per request (--budget-ms)")) << server_cut["warnings"];
}

TEST(Stream, TheSamplingAskedForIsSentAndStated) {
  RunningServer running(ExamplesOptions());
  const std::string scenario = PaperFig().dump();
  const auto plain = PostPlain(running, "/api/v1/synthesize", scenario);
  const auto coarse = PostPlain(running, "/api/v1/synthesize?max_samples=100&tolerance=0.01", scenario);
  ASSERT_TRUE(plain && coarse);
  ASSERT_EQ(coarse->status, 200) << coarse->body.substr(0, 300);
  EXPECT_LT(coarse->body.size() * 2, plain->body.size());
  const Json result = Json::parse(coarse->body);
  for (const auto& run : result["runs"]) {
    // The drawn path strays at most the tolerance asked, and rounding (7 digits of ≤ 5).
    EXPECT_LE(run["trajectory"]["tolerance"].get<double>(), 0.01 + 1e-5);
    EXPECT_GT(run["trajectory"]["tolerance"].get<double>(), 0.0);
  }
  const Streamed stream =
      PostStream(running, "/api/v1/synthesize?max_samples=100&tolerance=0.01", scenario, true);
  EXPECT_EQ(WithoutTiming(Rebuilt(stream.lines)), WithoutTiming(result));

  for (const auto& [query, names] : std::vector<std::pair<std::string, std::string>>{
           {"max_samples=2", "max_samples"},
           {"max_samples=2001", "max_samples"},
           {"max_samples=abc", "max_samples"},
           {"max_samples=12.5", "max_samples"},
           {"max_samples=", "max_samples"},
           {"tolerance=0", "tolerance"},
           {"tolerance=-1", "tolerance"},
           {"tolerance=nan", "tolerance"},
           {"tolerance=1e999", "tolerance"},
           {"tolerance=0.01&tolerance=0.02", "tolerance"},
           {"budget_ms=0", "budget_ms"},
           {"budget_ms=-5", "budget_ms"},
           {"budget_ms=1.5", "budget_ms"},
           {"budget_ms=3600001", "budget_ms"},
           {"budget_ms=", "budget_ms"},
           {"samples=10", "samples"}}) {
    SCOPED_TRACE(query);
    const auto refused = PostPlain(running, "/api/v1/synthesize?" + query, scenario);
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->status, 400);
    EXPECT_EQ(refused->get_header_value("Content-Type"), "application/problem+json");
    const Json problem = Json::parse(refused->body);
    EXPECT_EQ(problem["type"], "urn:funnelras:problem:invalid-parameter");
    EXPECT_NE(problem["detail"].get<std::string>().find("query parameter " + names + ":"),
              std::string::npos)
        << problem;
  }
}

}  // namespace
}  // namespace funnelras

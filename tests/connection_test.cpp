// The server's connection layer under abuse: slow and idle clients do not starve the cheap
// routes, a request must arrive within its deadline, syntheses wait for a CPU slot and are
// refused with 503 past a bounded wait, a stop ends trickling clients, a second server cannot
// share the port, and the browser's threats (a rebound Host, framing, caching, ranges, links
// out of the served folders) are refused. No test here measures speed: each waits for an
// event, with bounds far beyond it, so a shared machine's noise cannot fail them.

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cpu_slots.h"
#include "funnelras/http_server.h"
#include "server_util.h"

namespace funnelras {
namespace {

namespace fs = std::filesystem;
using http_test::ConnectLoopback;
using http_test::ExamplesOptions;
using http_test::Health;
using http_test::PaperFig;
using http_test::RawExchange;
using http_test::RawStatus;
using http_test::ReadResponse;
using http_test::RunningServer;
using http_test::WaitFor;
using http_test::WebTree;
using http_test::WriteText;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// A client that sends a request head one line at a time, `gap` apart, never finishing it,
// until the server closes the connection or `stop` is raised. Counts the closes it sees.
class Trickler {
 public:
  Trickler(int port, milliseconds gap, std::atomic<bool>* stop, std::atomic<int>* closed)
      : thread_([=] {
          const int fd = ConnectLoopback(port);
          if (fd < 0) return;
          bool open = send(fd, "GET /api/v1/health HTTP/1.1\r\n", 29, MSG_NOSIGNAL) == 29;
          while (open && !stop->load()) {
            const auto next = Clock::now() + gap;
            while (open && Clock::now() < next && !stop->load()) {
              char byte;
              const ssize_t n = recv(fd, &byte, 1, MSG_PEEK | MSG_DONTWAIT);
              if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)) {
                open = false;
                closed->fetch_add(1);
              }
              std::this_thread::sleep_for(milliseconds(10));
            }
            if (open && !stop->load()) open = send(fd, "X-Slow: 1\r\n", 11, MSG_NOSIGNAL) == 11;
          }
          close(fd);
        }) {}
  ~Trickler() { thread_.join(); }
  Trickler(const Trickler&) = delete;
  Trickler& operator=(const Trickler&) = delete;

 private:
  std::thread thread_;
};


TEST(Admission, TricklingClientsDoNotStarveTheHealthRoute) {
  ServerOptions options = ExamplesOptions();
  options.io_threads = 4;
  RunningServer running(options);
  std::atomic<bool> stop{false};
  std::atomic<int> closed{0};
  std::vector<std::unique_ptr<Trickler>> slow;
  for (int k = 0; k < 12; ++k) {
    slow.push_back(std::make_unique<Trickler>(running.port(), milliseconds(300), &stop, &closed));
  }
  ASSERT_TRUE(WaitFor([&] { return Health(running).is_object(); }));
  // Three times the I/O threads trickle, and every health request is still answered: each
  // new connection closes the one that has waited longest for its request.
  for (int k = 0; k < 10; ++k) {
    const Json health = Health(running);
    ASSERT_TRUE(health.is_object()) << "health request " << k;
  }
  const Json load = Health(running)["load"]["connections"];
  EXPECT_EQ(load["io_threads"], 4);
  EXPECT_GE(load["evicted"].get<int>(), 1) << load;
  // A trickler sees its connection closed at its next line, up to one gap (300 ms) later.
  EXPECT_TRUE(WaitFor([&] { return closed.load() >= 1; }, milliseconds(10000)));
  stop.store(true);
}

TEST(Admission, ARequestMustArriveWithinTheRequestTimeout) {
  ServerOptions options = ExamplesOptions();
  options.read_timeout = milliseconds(5000);  // never reached: bytes come every 100 ms
  options.request_timeout = milliseconds(300);
  RunningServer running(options);
  std::atomic<bool> stop{false};
  std::atomic<int> closed{0};
  {
    Trickler slow(running.port(), milliseconds(100), &stop, &closed);
    EXPECT_TRUE(WaitFor([&] { return closed.load() == 1; }));
    stop.store(true);
  }
  const Json load = Health(running)["load"]["connections"];
  EXPECT_GE(load["timed_out"].get<int>(), 1) << load;
}

// paper-fig with its target at (4.25, 4.5): the paper's strategy runs into any budget
// (issue 15), so each request holds its CPU slot for the whole budget.
std::string CostlyScenario() {
  Json scenario = PaperFig();
  Json& target = scenario["target"];
  target["lower"] = {4.0, 4.25};
  target["upper"] = {4.5, 4.75};
  return scenario.dump();
}

TEST(Admission, BusySlotsAnswer503WithRetryAfter) {
  ServerOptions options = ExamplesOptions();
  options.threads = 2;
  options.queue_wait = milliseconds(1);
  options.limits.budget = milliseconds(4000);
  RunningServer running(options);
  const std::string costly = CostlyScenario();
  std::vector<std::thread> holders;
  std::atomic<int> answered{0};
  for (int k = 0; k < 2; ++k) {
    holders.emplace_back([&] {
      auto client = running.Client();
      const auto answer = client.Post("/api/v1/synthesize", costly, "application/json");
      if (answer && answer->status == 200) answered.fetch_add(1);
    });
  }
  ASSERT_TRUE(WaitFor([&] { return Health(running)["load"]["cpu"]["busy"] == 2; }))
      << Health(running)["load"];
  auto client = running.Client();
  const auto refused = client.Post("/api/v1/synthesize", costly, "application/json");
  const bool both_still_busy = Health(running)["load"]["cpu"]["busy"] == 2;
  for (auto& thread : holders) thread.join();
  EXPECT_EQ(answered.load(), 2);
  ASSERT_TRUE(refused);
  if (!both_still_busy) GTEST_SKIP() << "a slot came free before the third request was refused";
  EXPECT_EQ(refused->status, 503) << refused->body;
  EXPECT_EQ(Json::parse(refused->body)["type"], "urn:funnelras:problem:busy");
  EXPECT_EQ(refused->get_header_value("Retry-After"), "4");
  EXPECT_GE(Health(running)["load"]["cpu"]["refused"].get<int>(), 1);
}

// A synthesis runs its starts on the slots that are free when it begins, besides its own, and
// gives them back with it; a pool never lends more than it has, and a lent slot never keeps a
// request out.
TEST(Admission, ASynthesisRunsItsStartsOnTheSlotsLeftFree) {
  http::CpuSlots pool(2, milliseconds(0));
  {
    std::optional<http::CpuSlots::Lease> own = pool.Acquire();
    ASSERT_TRUE(own);
    std::vector<http::CpuSlots::Lease> spare = own->Spare(5);
    EXPECT_EQ(spare.size(), 1u);
    EXPECT_EQ(pool.Stats()["busy"], 1);
    EXPECT_EQ(pool.Stats()["spare"], 1);
    EXPECT_TRUE(own->Spare(5).empty());
    // a lent slot never keeps a request out
    std::optional<http::CpuSlots::Lease> second = pool.Acquire();
    EXPECT_TRUE(second);
    EXPECT_FALSE(pool.Acquire());  // both held by requests now
  }
  EXPECT_EQ(pool.Stats()["busy"], 0);
  EXPECT_EQ(pool.Stats()["spare"], 0);
  EXPECT_EQ(pool.Stats()["spared"], 1);
  pool.Close();
  EXPECT_TRUE(pool.TryAcquire(2).empty());

  RunningServer running(ExamplesOptions());  // at least 2 slots
  auto client = running.Client();
  for (const char* accept : {"application/json", "application/x-ndjson"}) {
    const auto answer = client.Post("/api/v1/synthesize", {{"Accept", accept}}, PaperFig().dump(),
                                    "application/json");
    ASSERT_TRUE(answer);
    ASSERT_EQ(answer->status, 200) << accept;
  }
  const Json cpu = Health(running)["load"]["cpu"];
  EXPECT_GE(cpu["spared"].get<int>(), 2) << cpu;
  EXPECT_EQ(cpu["busy"], 0) << cpu;
  EXPECT_EQ(cpu["spare"], 0) << cpu;
}

// A page that aborts a stale request closes its connection: the synthesis it asked for stops
// (within the watchdog's 20 ms and the engine's next poll) instead of holding its CPU slot.
// The costly scenario's three starts, each taken four times, fail after ≈ 13 s each here,
// so the synthesis alone would hold the slot for minutes, far beyond the 20 s waited.
TEST(Admission, AClientThatGoesAwayStopsItsSynthesis) {
  ServerOptions options = ExamplesOptions();
  options.threads = 1;
  options.limits.budget = milliseconds(600000);
  RunningServer running(options);
  Json many = Json::parse(CostlyScenario());
  const Json starts = many["starts"];
  for (int copy = 0; copy < 3; ++copy) {
    for (const auto& start : starts) many["starts"].push_back(start);
  }
  const std::string costly = many.dump();
  const int fd = ConnectLoopback(running.port());
  ASSERT_GE(fd, 0);
  const std::string request = "POST /api/v1/synthesize HTTP/1.1\r\nHost: localhost\r\n"
                              "Content-Type: application/json\r\nContent-Length: " +
                              std::to_string(costly.size()) + "\r\n\r\n" + costly;
  ASSERT_EQ(send(fd, request.data(), request.size(), MSG_NOSIGNAL),
            static_cast<ssize_t>(request.size()));
  ASSERT_TRUE(WaitFor([&] { return Health(running)["load"]["cpu"]["busy"] == 1; }))
      << Health(running)["load"];
  close(fd);
  EXPECT_TRUE(WaitFor([&] { return Health(running)["load"]["cpu"]["busy"] == 0; }, milliseconds(20000)))
      << "the synthesis went on for a client that had gone: " << Health(running)["load"];
  EXPECT_GE(Health(running)["load"]["connections"]["abandoned"].get<int>(), 1);
  // The slot serves the next client.
  auto client = running.Client();
  const auto answer = client.Post("/api/v1/synthesize", PaperFig().dump(), "application/json");
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->status, 200);
}

TEST(Admission, StopClosesTricklingClientsAfterTheGrace) {
  ServerOptions options = ExamplesOptions();
  options.grace = milliseconds(200);
  RunningServer running(options);
  std::atomic<bool> stop{false};
  std::atomic<int> closed{0};
  {
    Trickler a(running.port(), milliseconds(500), &stop, &closed);
    Trickler b(running.port(), milliseconds(500), &stop, &closed);
    ASSERT_TRUE(WaitFor([&] { return Health(running)["load"]["connections"]["open"] >= 3; }));
    const auto begin = Clock::now();
    EXPECT_TRUE(running.StopAndJoin());
    // A hang check, not a speed test: without the pool's close, Stop() waited for ever.
    EXPECT_LT(Clock::now() - begin, std::chrono::seconds(20));
    EXPECT_TRUE(WaitFor([&] { return closed.load() == 2; }));
    stop.store(true);
  }
}

TEST(Binding, ASecondServerOnATakenPortCannotBind) {
  RunningServer first(ExamplesOptions());
  ServerOptions options = ExamplesOptions();
  options.port = first.port();
  HttpServer second(options);
  EXPECT_THROW(second.Bind(), BindError);
  EXPECT_TRUE(Health(first).is_object());
}

// ---- The browser's threats ----

class BrowserThreats : public ::testing::Test {
 protected:
  static ServerOptions With(const WebTree& tree, const fs::path& examples) {
    ServerOptions options;
    options.web_dir = tree.web();
    options.examples_dir = examples;
    options.allowed_hosts = {"studio.example"};
    // Far past every wait here: an answer that waited for a read to time out never comes.
    options.read_timeout = milliseconds(60000);
    return options;
  }

  BrowserThreats()
      : examples_(tree_.web().parent_path() / "examples"), running_(With(tree_, examples_)) {}

  int Status(const std::string& bytes) { return RawStatus(RawExchange(running_.port(), bytes)); }

  WebTree tree_;
  fs::path examples_;
  RunningServer running_;
};

std::string GetWithHost(const std::string& target, const std::string& host) {
  return "GET " + target + " HTTP/1.1\r\nHost: " + host + "\r\nConnection: close\r\n\r\n";
}

TEST_F(BrowserThreats, OnlyTheServersOwnHostNamesAreAnswered) {
  for (const char* host : {"localhost", "localhost:8080", "127.0.0.1:1", "[::1]:8080",
                           "studio.localhost", "STUDIO.example", "10.1.2.3", "localhost."}) {
    EXPECT_EQ(Status(GetWithHost("/api/v1/health", host)), 200) << host;
  }
  for (const char* host : {"attacker.example", "attacker.example:8080", "localhost.attacker.example",
                           "127.0.0.1.nip.io"}) {
    const std::string answer = RawExchange(running_.port(), GetWithHost("/api/v1/health", host));
    EXPECT_EQ(RawStatus(answer), 421) << host << "\n" << answer;
    EXPECT_NE(answer.find("misdirected-request"), std::string::npos) << host;
  }
  const std::string post = "POST /api/v1/synthesize HTTP/1.1\r\nHost: attacker.example\r\n"
                           "Origin: http://attacker.example\r\nContent-Type: application/json\r\n"
                           "Content-Length: 2\r\nConnection: close\r\n\r\n{}";
  EXPECT_EQ(Status(post), 421);
  EXPECT_EQ(Status("GET /api/v1/health HTTP/1.1\r\nConnection: close\r\n\r\n"), 400);
  EXPECT_EQ(Status(GetWithHost("/api/v1/health", "")), 400);  // an empty Host is none
  EXPECT_EQ(Status("GET /api/v1/health HTTP/1.1\r\nHost: localhost\r\nHost: localhost\r\n"
                   "Connection: close\r\n\r\n"),
            400);
  EXPECT_EQ(Status("GET /api/v1/health HTTP/1.0\r\n\r\n"), 200);  // HTTP/1.0 needs no Host
}

TEST_F(BrowserThreats, TheApiIsNeverCachedAndThePageNeverFramed) {
  auto client = running_.Client();
  const auto api = client.Get("/api/v1/health");
  ASSERT_TRUE(api);
  EXPECT_EQ(api->get_header_value("Cache-Control"), "no-store");
  const auto page = client.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  const std::string policy = page->get_header_value("Content-Security-Policy");
  EXPECT_NE(policy.find("frame-ancestors 'none'"), std::string::npos) << policy;
  EXPECT_NE(policy.find("script-src 'self'"), std::string::npos) << policy;
  EXPECT_NE(policy.find("object-src 'none'"), std::string::npos) << policy;
}

TEST_F(BrowserThreats, RangesAreIgnoredOnTheApiAndLimitedToOneOnFiles) {
  auto client = running_.Client();
  const auto api = client.Get("/api/v1/health", {{"Range", "bytes=0-,0-,0-"}});
  ASSERT_TRUE(api);
  EXPECT_EQ(api->status, 200);
  EXPECT_TRUE(Json::parse(api->body, nullptr, false).is_object());
  std::string many = "bytes=0-0";
  for (int k = 1; k < 400; ++k) many += ",0-0";
  const auto file = client.Get("/app.js", {{"Range", many}});
  ASSERT_TRUE(file);
  EXPECT_EQ(file->status, 200);
  EXPECT_EQ(file->body, "export const answer = 42;\n");
  const auto one = client.Get("/app.js", {{"Range", "bytes=0-5"}});
  ASSERT_TRUE(one);
  EXPECT_EQ(one->status, 206);
  EXPECT_EQ(one->body, "export");
}

TEST_F(BrowserThreats, LinksOutOfTheServedFoldersNameNothing) {
  const fs::path outside = tree_.web().parent_path() / "CMakeLists.txt";  // the sentinel
  fs::create_symlink(outside, tree_.web() / "leak.txt");
  fs::create_directories(examples_);
  fs::create_symlink(outside, examples_ / "leak.json");
  WriteText(examples_ / "broken.json", std::string("root:x:0:0:") + http_test::kSentinel);
  fs::copy_file(fs::path(FUNNELRAS_EXAMPLES_DIR) / "task1.json", examples_ / "task1.json");
  fs::create_symlink(examples_ / "task1.json", examples_ / "alias.json");  // inside: fine

  auto client = running_.Client();
  for (const char* path : {"/leak.txt", "/api/v1/examples/leak"}) {
    const auto answer = client.Get(path);
    ASSERT_TRUE(answer) << path;
    EXPECT_EQ(answer->status, 404) << path;
    EXPECT_EQ(answer->body.find(http_test::kSentinel), std::string::npos) << path;
  }
  const auto broken = client.Get("/api/v1/examples/broken");
  ASSERT_TRUE(broken);
  EXPECT_EQ(broken->status, 500);
  EXPECT_EQ(broken->body.find("root:x"), std::string::npos) << broken->body;
  const auto alias = client.Get("/api/v1/examples/alias");
  ASSERT_TRUE(alias);
  EXPECT_EQ(alias->status, 200);
  const auto list = client.Get("/api/v1/examples");
  ASSERT_TRUE(list);
  EXPECT_EQ(list->body.find("leak"), std::string::npos) << list->body;
}

TEST_F(BrowserThreats, ABodyOverTheLimitIsRefusedBeforeItIsSent) {
  const int fd = ConnectLoopback(running_.port());
  ASSERT_GE(fd, 0);
  const std::string head = "POST /api/v1/synthesize HTTP/1.1\r\nHost: localhost\r\n"
                           "Content-Type: application/json\r\nContent-Length: 104857600\r\n\r\n";
  ASSERT_EQ(send(fd, head.data(), head.size(), MSG_NOSIGNAL), static_cast<ssize_t>(head.size()));
  // Not a byte of the body is sent: the answer cannot wait for it.
  const std::string answer = ReadResponse(fd, milliseconds(30000));
  close(fd);
  EXPECT_EQ(RawStatus(answer), 413) << answer;
  EXPECT_NE(answer.find("--max-body"), std::string::npos);
}

}  // namespace
}  // namespace funnelras

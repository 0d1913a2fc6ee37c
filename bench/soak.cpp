// Soak test of a running `funnelras serve`: N client threads for a given time (and at most a
// given number of requests) mixing good requests, each answer checked, with bad ones from a
// representative set, each expected status checked. Counts requests by kind, wrong answers and
// transport errors, samples the server's resident memory after a warm-up and at the end, and
// fails on any wrong answer, a server that is gone, or memory growth past a bound.
//
// usage: soak --port PORT --pid PID [--seconds 300] [--clients 8] [--max-requests 2000000]
//             [--warmup 30] [--max-rss-growth 10] [--examples DIR]
// bench/soak.sh starts the server and runs this.

#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "funnelras/codec.h"
#include "funnelras/error.h"
#include "funnelras/scenario.h"
#include "funnelras/synthesize.h"

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

struct Flags {
  int port = 0;
  int pid = 0;
  int seconds = 300;
  int clients = 8;
  long max_requests = 2000000;
  int warmup = -1;  // -1: a tenth of the run, at most 30 s
  double max_rss_growth = 10.0;
  fs::path examples = FUNNELRAS_EXAMPLES_DIR;
};

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

Json WithoutTiming(Json result) {
  result.erase("timing");
  return result;
}

long RssKib(int pid) {
  std::ifstream status(std::string("/proc/").append(std::to_string(pid)).append("/status"));
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return -1;
}

bool Alive(int pid) { return kill(pid, 0) == 0; }

// One kind of request: how to send it and how to tell a right answer (empty) from a wrong one.
struct Kind {
  std::string name;
  bool good = true;
  int weight = 1;
  std::function<httplib::Result(httplib::Client&)> send;
  std::function<std::string(const httplib::Response&)> check;
};

// A problem+json answer with `status` (and the Allow header for a 405).
std::function<std::string(const httplib::Response&)> ExpectProblem(int status, std::string type,
                                                                   std::string pointer = "-",
                                                                   std::string allow = "") {
  return [=](const httplib::Response& res) -> std::string {
    if (res.status != status) {
      return std::string("HTTP ")
          .append(std::to_string(res.status))
          .append(", not ")
          .append(std::to_string(status));
    }
    if (res.get_header_value("Content-Type") != "application/problem+json") {
      return "Content-Type " + res.get_header_value("Content-Type");
    }
    const Json body = Json::parse(res.body, nullptr, false);
    if (!body.is_object() || body.value("status", 0) != status ||
        body.value("type", std::string()) != "urn:funnelras:problem:" + type) {
      return "problem " + res.body.substr(0, 200);
    }
    if (pointer != "-") {
      bool found = false;
      for (const auto& error : body.value("errors", Json::array())) {
        found = found || error.value("pointer", std::string("\x01")) == pointer;
      }
      if (!found) return "no error at " + pointer + ": " + res.body.substr(0, 200);
    }
    if (!allow.empty() && res.get_header_value("Allow") != allow) {
      return "Allow " + res.get_header_value("Allow");
    }
    return "";
  };
}

std::vector<Kind> Kinds(const Flags& flags) {
  std::vector<Kind> kinds;
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(flags.examples)) {
    if (entry.path().extension() == ".json") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());

  kinds.push_back({"health", true, 4, [](httplib::Client& c) { return c.Get("/api/v1/health"); },
                   [](const httplib::Response& res) -> std::string {
                     const Json body = Json::parse(res.body, nullptr, false);
                     if (res.status != 200 || !body.is_object() ||
                         body.value("status", std::string()) != "ok") {
                       return "health: " + res.body.substr(0, 200);
                     }
                     return "";
                   }});
  kinds.push_back({"examples", true, 2,
                   [](httplib::Client& c) { return c.Get("/api/v1/examples"); },
                   [names](const httplib::Response& res) -> std::string {
                     const Json body = Json::parse(res.body, nullptr, false);
                     std::vector<std::string> got;
                     if (res.status == 200 && body.is_array()) {
                       for (const auto& item : body) got.push_back(item.value("name", ""));
                     }
                     std::sort(got.begin(), got.end());  // the server sorts by file name
                     return got == names ? "" : "examples: " + res.body.substr(0, 200);
                   }});
  // Every example, each answer equal to the engine's in process (the result is
  // deterministic: seeded, and the timing field aside).
  for (const auto& name : names) {
    const std::string text = ReadText(flags.examples / (name + ".json"));
    std::shared_ptr<const Json> reference;
    try {
      const funnelras::Scenario scenario = funnelras::codec::ScenarioFromJson(Json::parse(text));
      reference = std::make_shared<const Json>(
          WithoutTiming(funnelras::codec::ResultToJson(scenario, funnelras::Synthesize(scenario))));
    } catch (const funnelras::ScenarioError& e) {
      // An example the engine refuses (task1-paper-mu: Erratum 3) is a 422 naming the field.
      kinds.push_back({"synthesize " + name + " (422)", true, 2,
                       [text](httplib::Client& c) {
                         return c.Post("/api/v1/synthesize", text, "application/json");
                       },
                       ExpectProblem(422, "invalid-scenario",
                                     e.errors().empty() ? "-" : e.errors().front().pointer)});
      continue;
    }
    kinds.push_back(
        {"synthesize " + name, true, 2,
         [text](httplib::Client& c) {
           return c.Post("/api/v1/synthesize", text, "application/json");
         },
         [reference, name](const httplib::Response& res) -> std::string {
           if (res.status != 200) return std::string("HTTP ").append(std::to_string(res.status));
           const Json body = Json::parse(res.body, nullptr, false);
           if (!body.is_object() || body.value("stopped", true) || !body.contains("runs") ||
               body["runs"].size() != (*reference)["runs"].size()) {
             return name + ": " + res.body.substr(0, 200);
           }
           for (std::size_t k = 0; k < body["runs"].size(); ++k) {
             if (body["runs"][k].value("status", "") !=
                 (*reference)["runs"][k].value("status", "")) {
               return name + ": run status " + body["runs"][k].value("status", "");
             }
           }
           return WithoutTiming(body) == *reference ? "" : name + ": a different result";
         }});
  }

  const std::string paper = ReadText(flags.examples / "paper-fig.json");
  Json wrong_type = Json::parse(paper);
  wrong_type["obstacles"][2]["radius"] = "big";
  const std::string wrong_type_text = wrong_type.dump();
  const auto post = [](std::string body, std::string type) {
    return [body, type](httplib::Client& c) {
      return c.Post("/api/v1/synthesize", body, type.c_str());
    };
  };
  kinds.push_back({"bad JSON", false, 1,
                   post(paper.substr(0, paper.size() / 2), "application/json"),
                   ExpectProblem(400, "invalid-json", "")});
  kinds.push_back({"NaN literal", false, 1, post("{\"a\": NaN}", "application/json"),
                   ExpectProblem(400, "invalid-json", "")});
  kinds.push_back({"wrong type", false, 1, post(wrong_type_text, "application/json"),
                   ExpectProblem(422, "invalid-scenario", "/obstacles/2/radius")});
  kinds.push_back({"wrong media type", false, 1, post(paper, "text/plain"),
                   ExpectProblem(415, "unsupported-media-type")});
  kinds.push_back({"wrong method", false, 1,
                   [](httplib::Client& c) { return c.Delete("/api/v1/synthesize"); },
                   ExpectProblem(405, "method-not-allowed", "-", "POST")});
  kinds.push_back({"traversal", false, 1,
                   [](httplib::Client& c) { return c.Get("/%2e%2e/%2e%2e/etc/passwd"); },
                   ExpectProblem(404, "not-found")});
  kinds.push_back({"unknown route", false, 1,
                   [](httplib::Client& c) { return c.Get("/api/v1/nope"); },
                   ExpectProblem(404, "not-found")});
  kinds.push_back({"body over the limit", false, 1,
                   post(std::string(1024 * 1024 + 1, ' '), "application/json"),
                   ExpectProblem(413, "body-too-large")});
  return kinds;
}

struct Tally {
  long requests = 0;
  long wrong = 0;
  long errors = 0;
};

double Percentile(std::vector<double>& values, double p) {
  if (values.empty()) return 0;
  const auto k = static_cast<std::size_t>(p / 100.0 * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

int Usage() {
  std::cerr << "usage: soak --port PORT --pid PID [--seconds S] [--clients N] "
               "[--max-requests N] [--warmup S] [--max-rss-growth PERCENT] [--examples DIR]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  // A connection the server ends while a request is still being written is a transport error
  // to count, not a signal that kills the client.
  signal(SIGPIPE, SIG_IGN);
  Flags flags;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) return Usage();
    const char* value = argv[++i];
    if (flag == "--port") {
      flags.port = std::atoi(value);
    } else if (flag == "--pid") {
      flags.pid = std::atoi(value);
    } else if (flag == "--seconds") {
      flags.seconds = std::atoi(value);
    } else if (flag == "--clients") {
      flags.clients = std::atoi(value);
    } else if (flag == "--max-requests") {
      flags.max_requests = std::atol(value);
    } else if (flag == "--warmup") {
      flags.warmup = std::atoi(value);
    } else if (flag == "--max-rss-growth") {
      flags.max_rss_growth = std::atof(value);
    } else if (flag == "--examples") {
      flags.examples = value;
    } else {
      return Usage();
    }
  }
  if (flags.port <= 0 || flags.pid <= 0 || flags.seconds <= 0 || flags.clients <= 0 ||
      flags.max_requests <= 0) {
    return Usage();
  }
  if (flags.warmup < 0) flags.warmup = std::min(30, flags.seconds / 10);

  const std::vector<Kind> kinds = Kinds(flags);
  std::vector<std::size_t> wheel;  // kind indices, each as often as its weight
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    for (int w = 0; w < kinds[k].weight; ++w) wheel.push_back(k);
  }

  std::atomic<long> issued{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::vector<Tally> tallies(kinds.size());
  std::vector<double> latencies_ms;
  std::vector<std::string> first_wrong;

  const auto begin = Clock::now();
  const auto end = begin + std::chrono::seconds(flags.seconds);
  std::vector<std::thread> clients;
  for (int t = 0; t < flags.clients; ++t) {
    clients.emplace_back([&, t] {
      std::mt19937 random(static_cast<std::mt19937::result_type>(1000 + t));  // seeded
      std::vector<Tally> mine(kinds.size());
      std::vector<double> my_latencies;
      std::vector<std::string> my_wrong;
      httplib::Client client("127.0.0.1", flags.port);
      client.set_connection_timeout(5);
      client.set_read_timeout(60);
      client.set_write_timeout(30);
      while (!stop.load() && Clock::now() < end && issued.fetch_add(1) < flags.max_requests) {
        const std::size_t k = wheel[random() % wheel.size()];
        const auto sent = Clock::now();
        const httplib::Result result = kinds[k].send(client);
        my_latencies.push_back(
            std::chrono::duration<double, std::milli>(Clock::now() - sent).count());
        Tally& tally = mine[k];
        ++tally.requests;
        if (!result) {
          ++tally.errors;
          if (my_wrong.size() < 3) {
            my_wrong.push_back(kinds[k].name + ": transport error " +
                               httplib::to_string(result.error()));
          }
          continue;
        }
        const std::string problem = kinds[k].check(*result);
        if (!problem.empty()) {
          ++tally.wrong;
          if (my_wrong.size() < 3) my_wrong.push_back(kinds[k].name + ": " + problem);
        }
      }
      const std::lock_guard<std::mutex> lock(mutex);
      for (std::size_t k = 0; k < kinds.size(); ++k) {
        tallies[k].requests += mine[k].requests;
        tallies[k].wrong += mine[k].wrong;
        tallies[k].errors += mine[k].errors;
      }
      latencies_ms.insert(latencies_ms.end(), my_latencies.begin(), my_latencies.end());
      first_wrong.insert(first_wrong.end(), my_wrong.begin(), my_wrong.end());
    });
  }

  // Memory after the warm-up, then watch that the server stays up.
  long rss_before = -1;
  bool server_gone = false;
  while (Clock::now() < end && issued.load() < flags.max_requests) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (!Alive(flags.pid)) {
      server_gone = true;
      stop.store(true);
      break;
    }
    if (rss_before < 0 && Clock::now() - begin >= std::chrono::seconds(flags.warmup)) {
      rss_before = RssKib(flags.pid);
    }
  }
  for (auto& thread : clients) thread.join();
  const double elapsed = std::chrono::duration<double>(Clock::now() - begin).count();
  server_gone = server_gone || !Alive(flags.pid);
  const long rss_after = server_gone ? -1 : RssKib(flags.pid);
  if (rss_before < 0) rss_before = rss_after;

  Tally good;
  Tally bad;
  std::printf("funnelras soak: %d clients, %.1f s, port %d, server pid %d\n", flags.clients,
              elapsed, flags.port, flags.pid);
  std::printf("%-32s %10s %8s %8s\n", "kind", "requests", "wrong", "errors");
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    const Tally& t = tallies[k];
    std::printf("%-32s %10ld %8ld %8ld\n",
                (kinds[k].name + (kinds[k].good ? "" : " (bad)")).c_str(), t.requests, t.wrong,
                t.errors);
    Tally& sum = kinds[k].good ? good : bad;
    sum.requests += t.requests;
    sum.wrong += t.wrong;
    sum.errors += t.errors;
  }
  const long requests = good.requests + bad.requests;
  const long wrong = good.wrong + bad.wrong;
  const long errors = good.errors + bad.errors;
  std::printf("%-32s %10ld %8ld %8ld\n", "all good requests", good.requests, good.wrong,
              good.errors);
  std::printf("%-32s %10ld %8ld %8ld\n", "all bad requests", bad.requests, bad.wrong, bad.errors);
  std::printf("%-32s %10ld %8ld %8ld\n", "total", requests, wrong, errors);
  std::printf("throughput: %.1f requests/s\n", static_cast<double>(requests) / elapsed);
  std::printf(
      "latency: p50 %.1f ms, p99 %.1f ms, max %.1f ms\n", Percentile(latencies_ms, 50),
      Percentile(latencies_ms, 99),
      latencies_ms.empty() ? 0.0 : *std::max_element(latencies_ms.begin(), latencies_ms.end()));
  const double growth = rss_before > 0 ? 100.0 * static_cast<double>(rss_after - rss_before) /
                                             static_cast<double>(rss_before)
                                       : 0.0;
  std::printf("server RSS: %ld KiB after a %d s warm-up, %ld KiB at the end (%+.1f%%)\n",
              rss_before, flags.warmup, rss_after, growth);
  for (const auto& line : first_wrong) std::printf("  first wrong: %s\n", line.c_str());

  bool ok = true;
  if (server_gone) {
    std::printf("FAIL: the server process is gone\n");
    ok = false;
  }
  if (wrong > 0) {
    std::printf("FAIL: %ld wrong answers\n", wrong);
    ok = false;
  }
  if (errors > 0) {
    std::printf("FAIL: %ld transport errors\n", errors);
    ok = false;
  }
  if (!server_gone && growth >= flags.max_rss_growth) {
    std::printf("FAIL: RSS grew %.1f%% (bound %.0f%%)\n", growth, flags.max_rss_growth);
    ok = false;
  }
  std::printf("%s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}

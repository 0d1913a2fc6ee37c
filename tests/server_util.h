#pragma once
// What the server's test suites share: a real server on an ephemeral loopback port, a web
// directory with a file beside it that nothing may serve, and a raw socket that sends bytes
// exactly as given (for what a well-behaved client would never send).

#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "funnelras/http_server.h"

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

namespace funnelras::http_test {

/// The content of the file beside the web directory: no response may ever carry it.
inline constexpr const char* kSentinel = "SENTINEL-OUTSIDE-WEB-DIR";

std::string ReadText(const std::filesystem::path& path);
/// Writes `text` to `path`, creating its directories.
void WriteText(const std::filesystem::path& path, const std::string& text);
/// A directory of the running test's own, <tmp>/<prefix>-<pid>-<test name>, created (CTest
/// runs the tests side by side).
std::filesystem::path TestDir(const std::string& prefix);
/// examples/paper-fig.json: its path, and the file as parsed JSON.
extern const std::string kPaperFigPath;
nlohmann::json PaperFig();
/// A result without its "timing" (wall-clock, the one part that differs between runs).
nlohmann::json WithoutTiming(nlohmann::json result);

/// A temporary web directory with one file of each served type, inside a root that also
/// holds CMakeLists.txt containing kSentinel (the traversal target). Removed on scope exit.
class WebTree {
 public:
  WebTree();
  ~WebTree();
  WebTree(const WebTree&) = delete;
  WebTree& operator=(const WebTree&) = delete;

  std::filesystem::path web() const { return root_ / "web"; }

 private:
  std::filesystem::path root_;
};

/// bind_to_any_port, then Listen() on a thread of the test's; stopped and joined on scope exit.
class RunningServer {
 public:
  explicit RunningServer(ServerOptions options);
  ~RunningServer();
  RunningServer(const RunningServer&) = delete;
  RunningServer& operator=(const RunningServer&) = delete;

  /// Stops the server and joins its thread; returns what Listen() returned.
  bool StopAndJoin();

  /// A client of this server with generous timeouts (connect 5 s, read 60 s, write 10 s).
  httplib::Client Client() const;
  int port() const { return port_; }
  HttpServer& server() { return *server_; }

 private:
  std::unique_ptr<HttpServer> server_;
  int port_ = 0;
  bool listened_ = false;
  std::thread thread_;
};

/// Default options serving examples/.
ServerOptions ExamplesOptions();

/// GET /api/v1/health's body, or null when it does not answer 200.
nlohmann::json Health(const RunningServer& running);

/// Waits until `ready` holds, polling every 20 ms, for at most `wait`.
template <typename Ready>
bool WaitFor(Ready ready, std::chrono::milliseconds wait = std::chrono::milliseconds(30000)) {
  const auto deadline = std::chrono::steady_clock::now() + wait;
  while (std::chrono::steady_clock::now() < deadline) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return ready();
}

/// A server of the examples and the calls a job test makes of it: post a body, get a JSON
/// answer (expecting a status), poll a job until it has finished.
class JobServer {
 public:
  JobServer();
  httplib::Result Post(const std::string& path, const nlohmann::json& body) const;
  /// The answer's JSON (null if it does not answer); a failure unless its status is `status`.
  nlohmann::json Get(const std::string& path, int status = 200) const;
  /// Posts a job to `path`: the job as the 202 describes it (a failure unless 202 with its
  /// URL in Location).
  nlohmann::json Start(const std::string& path, const nlohmann::json& body) const;
  /// Polls the job (every 20 ms, for up to 120 s) until it has finished; its last state.
  nlohmann::json Finish(const nlohmann::json& job) const;
  /// The pointers a 422 answer to posting `body` names, in order (a failure unless 422).
  std::vector<std::string> ErrorPointers(const std::string& path, const nlohmann::json& body) const;
  /// The text of a finished job's result (a failure unless 200).
  std::string ResultText(const nlohmann::json& state) const;
  RunningServer& running() { return running_; }

 private:
  RunningServer running_;
};

/// A TCP connection to 127.0.0.1:`port`, or -1.
int ConnectLoopback(int port);

/// Sends `bytes` as they are (no client-side normalization) and reads one whole response, or
/// until the server closes or `wait` passes. Empty if the server answered nothing.
std::string RawExchange(int port, const std::string& bytes,
                        std::chrono::milliseconds wait = std::chrono::seconds(10));

/// Reads from `fd` until one whole response (by its Content-Length) is in, the peer closes or
/// `wait` passes.
std::string ReadResponse(int fd, std::chrono::milliseconds wait);

/// The status of a raw response ("HTTP/1.1 404 Not Found" -> 404), or -1.
int RawStatus(const std::string& response);

}  // namespace funnelras::http_test

#include "server_util.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

namespace funnelras::http_test {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

fs::path TestDir(const std::string& prefix) {
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::temp_directory_path() /
                       (prefix + "-" + std::to_string(getpid()) + "-" + test->name());
  fs::create_directories(dir);
  return dir;
}

const std::string kPaperFigPath = std::string(FUNNELRAS_EXAMPLES_DIR) + "/paper-fig.json";

nlohmann::json PaperFig() {
  return nlohmann::json::parse(ReadText(kPaperFigPath));
}

nlohmann::json WithoutTiming(nlohmann::json result) {
  result.erase("timing");
  return result;
}

WebTree::WebTree() {
  std::string pattern = (fs::temp_directory_path() / "funnelras-server-test-XXXXXX").string();
  const char* made = mkdtemp(pattern.data());
  if (made == nullptr) throw std::runtime_error("mkdtemp failed");
  root_ = made;
  WriteText(root_ / "CMakeLists.txt", kSentinel);
  WriteText(root_ / "web" / "index.html", "<!doctype html><title>funnelras</title>");
  WriteText(root_ / "web" / "app.js", "export const answer = 42;\n");
  WriteText(root_ / "web" / "style.css", "body { margin: 0; }\n");
  WriteText(root_ / "web" / "data.json", "{\"ok\": true}\n");
  WriteText(root_ / "web" / "logo.png", std::string("\x89PNG\r\n\x1a\n", 8));
  WriteText(root_ / "web" / "icon.svg", "<svg xmlns=\"http://www.w3.org/2000/svg\"/>");
  WriteText(root_ / "web" / "sub" / "index.html", "<!doctype html><title>sub</title>");
}

WebTree::~WebTree() {
  std::error_code ec;
  fs::remove_all(root_, ec);
}

RunningServer::RunningServer(ServerOptions options)
    : server_(std::make_unique<HttpServer>(std::move(options))) {
  port_ = server_->BindToAnyPort();
  // The socket listens once bound, so a client may connect before the accept loop runs.
  thread_ = std::thread([this] { listened_ = server_->Listen(); });
}

RunningServer::~RunningServer() { StopAndJoin(); }

bool RunningServer::StopAndJoin() {
  server_->Stop();
  if (thread_.joinable()) thread_.join();
  return listened_;
}

httplib::Client RunningServer::Client() const {
  httplib::Client client("127.0.0.1", port_);
  client.set_connection_timeout(5);
  client.set_read_timeout(60);
  client.set_write_timeout(10);
  return client;
}

ServerOptions ExamplesOptions() {
  ServerOptions options;
  options.examples_dir = FUNNELRAS_EXAMPLES_DIR;
  return options;
}

nlohmann::json Health(const RunningServer& running) {
  auto client = running.Client();
  const auto answer = client.Get("/api/v1/health");
  if (!answer || answer->status != 200) return nlohmann::json();
  return nlohmann::json::parse(answer->body);
}

JobServer::JobServer() : running_(ExamplesOptions()) {}

httplib::Result JobServer::Post(const std::string& path, const nlohmann::json& body) const {
  auto client = running_.Client();
  return client.Post(path.c_str(), body.dump(), "application/json");
}

nlohmann::json JobServer::Get(const std::string& path, int status) const {
  auto client = running_.Client();
  const auto result = client.Get(path.c_str());
  EXPECT_TRUE(result) << path;
  if (!result) return nullptr;
  EXPECT_EQ(result->status, status) << path << ": " << result->body;
  return nlohmann::json::parse(result->body);
}

nlohmann::json JobServer::Start(const std::string& path, const nlohmann::json& body) const {
  const auto result = Post(path, body);
  EXPECT_TRUE(result) << path;
  if (!result) return nullptr;
  EXPECT_EQ(result->status, 202) << result->body;
  if (result->status != 202) return nullptr;
  const nlohmann::json job = nlohmann::json::parse(result->body);
  EXPECT_EQ(result->get_header_value("Location"), job["url"]);
  return job;
}

nlohmann::json JobServer::Finish(const nlohmann::json& job) const {
  nlohmann::json state;
  if (!job.is_object()) return state;
  EXPECT_TRUE(WaitFor(
      [&] {
        state = Get(job["url"].get<std::string>());
        return state.is_object() && state["state"] != "queued" && state["state"] != "running";
      },
      std::chrono::milliseconds(120000)));
  return state;
}

std::vector<std::string> JobServer::ErrorPointers(const std::string& path,
                                                  const nlohmann::json& body) const {
  std::vector<std::string> out;
  const auto result = Post(path, body);
  EXPECT_TRUE(result) << path;
  if (!result) return out;
  EXPECT_EQ(result->status, 422) << result->body;
  const nlohmann::json problem = nlohmann::json::parse(result->body);
  for (const auto& e : problem["errors"]) out.push_back(e["pointer"]);
  return out;
}

std::string JobServer::ResultText(const nlohmann::json& state) const {
  if (!state.is_object() || !state.contains("result_url")) {
    ADD_FAILURE() << "the job has no result: " << state.dump();
    return "";
  }
  auto client = running_.Client();
  const auto result = client.Get(state["result_url"].get<std::string>().c_str());
  EXPECT_TRUE(result);
  if (!result) return "";
  EXPECT_EQ(result->status, 200) << result->body.substr(0, 300);
  return result->body;
}

int ConnectLoopback(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

std::string ReadResponse(int fd, std::chrono::milliseconds wait) {
  std::string response;
  char buffer[4096];
  const auto deadline = Clock::now() + wait;
  while (Clock::now() < deadline) {
    pollfd ready{fd, POLLIN, 0};
    if (poll(&ready, 1, 50) <= 0) continue;
    const ssize_t n = recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    response.append(buffer, static_cast<std::size_t>(n));
    // One whole response is enough; a kept-alive connection would only close on timeout.
    static const std::regex kLength(R"(\r\nContent-Length: *(\d+)\r\n)", std::regex::icase);
    const auto head_end = response.find("\r\n\r\n");
    std::smatch length;
    const std::string head = response.substr(0, head_end);
    if (head_end != std::string::npos && std::regex_search(head, length, kLength) &&
        response.size() >= head_end + 4 + std::stoul(length[1].str())) {
      break;
    }
  }
  return response;
}

std::string RawExchange(int port, const std::string& bytes, std::chrono::milliseconds wait) {
  const int fd = ConnectLoopback(port);
  if (fd < 0) return "";
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  std::string response = ReadResponse(fd, wait);
  close(fd);
  return response;
}

int RawStatus(const std::string& response) {
  if (response.size() < 12 || response.rfind("HTTP/1.", 0) != 0) return -1;
  return std::atoi(response.c_str() + 9);
}

}  // namespace funnelras::http_test

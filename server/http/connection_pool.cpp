#include "connection_pool.h"

#include <arpa/inet.h>
#include <dirent.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <string>
#include <utility>

namespace funnelras::http {
namespace {

using Clock = std::chrono::steady_clock;

// How long a connection runs on its thread before it may be closed to make room: long enough
// to read a request that arrived while it was queued.
constexpr std::chrono::milliseconds kEvictionGrace{100};
// How often the watchdog looks at the open connections: a client that has gone (a page that
// aborted a stale request at a drag's release) stops its synthesis within this, so that it
// does not take the cores from the request that superseded it (100 ms before; the look is one
// recv(MSG_PEEK) a connection in hand).
constexpr std::chrono::milliseconds kWatchPeriod{20};

// "address:port" of a socket's end (getsockname or getpeername), or "" if it has none.
std::string Address(int fd, bool peer, int* port) {
  sockaddr_storage address{};
  socklen_t length = sizeof address;
  auto* raw = reinterpret_cast<sockaddr*>(&address);
  if ((peer ? getpeername(fd, raw, &length) : getsockname(fd, raw, &length)) != 0) return "";
  char text[INET6_ADDRSTRLEN] = {};
  if (address.ss_family == AF_INET) {
    const auto* in = reinterpret_cast<const sockaddr_in*>(&address);
    inet_ntop(AF_INET, &in->sin_addr, text, sizeof text);
    *port = ntohs(in->sin_port);
  } else if (address.ss_family == AF_INET6) {
    const auto* in = reinterpret_cast<const sockaddr_in6*>(&address);
    inet_ntop(AF_INET6, &in->sin6_addr, text, sizeof text);
    *port = ntohs(in->sin6_port);
  } else {
    return "";
  }
  return std::string(text) + ":" + std::to_string(*port);
}

// The process's open descriptors.
std::vector<int> OpenDescriptors() {
  std::vector<int> fds;
  DIR* dir = opendir("/proc/self/fd");
  if (dir == nullptr) return fds;
  const int own = dirfd(dir);
  while (const dirent* entry = readdir(dir)) {
    char* end = nullptr;
    const long fd = std::strtol(entry->d_name, &end, 10);
    if (end != entry->d_name && *end == '\0' && fd != own) fds.push_back(static_cast<int>(fd));
  }
  closedir(dir);
  return fds;
}

}  // namespace

thread_local ConnectionPool::Connection* ConnectionPool::t_current = nullptr;
thread_local ConnectionPool* ConnectionPool::t_pool = nullptr;

ConnectionPool::ConnectionPool(int port, ConnectionLimits limits)
    : port_(port), limits_(limits) {
  const std::size_t n = std::max<std::size_t>(1, limits_.io_threads);
  threads_.reserve(n);
  for (std::size_t k = 0; k < n; ++k) threads_.emplace_back([this] { Work(); });
  watchdog_ = std::thread([this] { Watch(); });
}

ConnectionPool::~ConnectionPool() { shutdown(); }

std::shared_ptr<ConnectionPool::Connection> ConnectionPool::Register() {
  // On the accepting thread, right after accept(): the new connection is the one connected
  // socket on our port that is not registered under its peer yet. A descriptor that is
  // registered under another peer was closed and reused: its old entry is finished.
  for (const int fd : OpenDescriptors()) {
    int local_port = 0, peer_port = 0;
    if (Address(fd, false, &local_port).empty() || local_port != port_) continue;
    const std::string peer = Address(fd, true, &peer_port);
    if (peer.empty()) continue;  // the listening socket
    const bool known = std::any_of(open_.begin(), open_.end(), [&](const auto& c) {
      return c->fd == fd && c->peer == peer;
    });
    if (known) continue;
    auto connection = std::make_shared<Connection>();
    connection->fd = fd;
    connection->peer = peer;
    connection->since = Clock::now();
    return connection;
  }
  return nullptr;
}

void ConnectionPool::enqueue(std::function<void()> fn) {
  std::unique_lock<std::mutex> lock(mutex_);
  ++accepted_;
  std::shared_ptr<Connection> connection = Register();
  if (connection == nullptr) {
    ++unknown_;
  } else {
    open_.push_back(connection);
  }
  if (stopping_ || queue_.size() >= limits_.max_queued) {
    // Nobody will serve it soon: the task still runs (it closes the socket), at once.
    if (connection) CloseLocked(*connection);
    ++refused_;
  }
  queue_.push_back({std::move(connection), std::move(fn)});
  MakeRoomLocked();
  lock.unlock();
  work_ready_.notify_one();
}

void ConnectionPool::CloseLocked(Connection& connection) {
  if (connection.closed_by_pool) return;
  connection.closed_by_pool = true;
  // Its task may have closed the socket a moment ago and the descriptor be another
  // connection's already: only the same peer is ours to close.
  int port = 0;
  if (Address(connection.fd, true, &port) != connection.peer) return;
  // Wakes the I/O thread blocked on it: its next read sees the end and cpp-httplib closes
  // the socket as for any client that went away. The descriptor stays open until then, so
  // it cannot be reused under us.
  ::shutdown(connection.fd, SHUT_RDWR);
}

void ConnectionPool::MakeRoomLocked() {
  const std::size_t idle_threads = threads_.size() - std::min(busy_, threads_.size());
  if (queue_.size() <= idle_threads) return;
  std::size_t needed = queue_.size() - idle_threads;
  // The connections waiting longest for their next request go first, once they have had a
  // moment on their thread to read a request that came in while they were queued.
  const auto now = Clock::now();
  std::vector<Connection*> waiting;
  for (const auto& c : open_) {
    if (c->started && !c->closed_by_pool && c->phase == Phase::kWaiting &&
        now - c->started_at >= kEvictionGrace) {
      waiting.push_back(c.get());
    }
  }
  std::sort(waiting.begin(), waiting.end(),
            [](const Connection* a, const Connection* b) { return a->since < b->since; });
  for (Connection* c : waiting) {
    if (needed == 0) break;
    CloseLocked(*c);
    ++evicted_;
    --needed;
  }
}

Clock::time_point ConnectionPool::DeadlineLocked(const Connection& connection) const {
  switch (connection.phase) {
    case Phase::kWaiting: return connection.since + limits_.keep_alive_idle + limits_.request_timeout;
    case Phase::kAnswering: return connection.since + limits_.request_timeout;
    case Phase::kInHand: break;
  }
  return Clock::time_point::max();
}

void ConnectionPool::Work() {
  t_pool = this;
  for (;;) {
    Task task;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      work_ready_.wait(lock, [this] { return !queue_.empty() || shut_down_; });
      if (queue_.empty()) return;
      task = std::move(queue_.front());
      queue_.pop_front();
      ++busy_;
      if (task.connection) {
        task.connection->started = true;
        task.connection->started_at = Clock::now();
      }
    }
    t_current = task.connection.get();
    task.run();  // cpp-httplib's own: serves the connection, then closes the socket
    t_current = nullptr;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      --busy_;
      if (task.connection) {
        open_.erase(std::remove(open_.begin(), open_.end(), task.connection), open_.end());
      }
    }
    watch_wake_.notify_one();
  }
}

void ConnectionPool::Watch() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!shut_down_) {
    watch_wake_.wait_for(lock, kWatchPeriod);
    const auto now = Clock::now();
    for (const auto& c : open_) {
      if (c->started && !c->closed_by_pool && now > DeadlineLocked(*c)) {
        CloseLocked(*c);
        ++timed_out_;
      }
      // The request's body is read, so a read that would see the end of the stream (or a
      // reset) means the client has gone: nobody will read the answer.
      if (c->started && !c->closed_by_pool && c->phase == Phase::kInHand && !c->gone.load()) {
        char byte = 0;
        const ssize_t got = recv(c->fd, &byte, 1, MSG_PEEK | MSG_DONTWAIT);
        if (got == 0 || (got < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
          c->gone.store(true);
          ++abandoned_;
        }
      }
    }
    MakeRoomLocked();
  }
}

void ConnectionPool::shutdown() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (shut_down_) return;
  stopping_ = true;
  // Connections with no request in hand go now; requests in hand get the grace period.
  const auto until = Clock::now() + limits_.grace;
  for (;;) {
    bool in_hand = false;
    for (const auto& c : open_) {
      if (c->closed_by_pool) continue;
      if (c->started && c->phase != Phase::kWaiting) {
        in_hand = true;
      } else {
        CloseLocked(*c);
      }
    }
    if (!in_hand || Clock::now() >= until) break;
    watch_wake_.wait_for(lock, std::chrono::milliseconds(20));
  }
  for (const auto& c : open_) CloseLocked(*c);
  shut_down_ = true;
  lock.unlock();
  work_ready_.notify_all();
  watch_wake_.notify_all();
  for (auto& thread : threads_) {
    if (thread.joinable()) thread.join();
  }
  if (watchdog_.joinable()) watchdog_.join();
}

ConnectionPool* ConnectionPool::Current() { return t_pool; }

void ConnectionPool::LingeringClose(std::chrono::milliseconds wait) {
  if (t_current == nullptr) return;
  const int fd = t_current->fd;
  ::shutdown(fd, SHUT_WR);
  const auto until = Clock::now() + wait;
  char sink[16384];
  for (auto now = Clock::now(); now < until; now = Clock::now()) {
    pollfd ready{fd, POLLIN, 0};
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - now);
    if (poll(&ready, 1, static_cast<int>(left.count()) + 1) <= 0) break;
    if (recv(fd, sink, sizeof sink, 0) <= 0) break;  // the client's end, or its reset
  }
}

void ConnectionPool::RequestInHand() {
  if (t_pool == nullptr || t_current == nullptr) return;
  std::lock_guard<std::mutex> lock(t_pool->mutex_);
  t_current->phase = Phase::kInHand;
  t_current->gone.store(false);
}

const std::atomic<bool>* ConnectionPool::ClientGone() {
  return t_pool == nullptr || t_current == nullptr ? nullptr : &t_current->gone;
}

void ConnectionPool::Abandon() {
  if (t_pool == nullptr || t_current == nullptr) return;
  std::lock_guard<std::mutex> lock(t_pool->mutex_);
  if (!t_current->gone.exchange(true)) ++t_pool->abandoned_;
}

void ConnectionPool::Answering() {
  if (t_pool == nullptr || t_current == nullptr) return;
  std::lock_guard<std::mutex> lock(t_pool->mutex_);
  t_current->phase = Phase::kAnswering;
  t_current->since = Clock::now();
}

void ConnectionPool::Answered() {
  if (t_pool == nullptr || t_current == nullptr) return;
  std::lock_guard<std::mutex> lock(t_pool->mutex_);
  t_current->phase = Phase::kWaiting;
  t_current->since = Clock::now();
}

nlohmann::json ConnectionPool::Stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return {{"io_threads", threads_.size()}, {"open", open_.size()},   {"busy", busy_},
          {"queued", queue_.size()},      {"accepted", accepted_}, {"evicted", evicted_},
          {"timed_out", timed_out_},      {"refused", refused_},   {"untracked", unknown_},
          {"abandoned", abandoned_}};
}

}  // namespace funnelras::http

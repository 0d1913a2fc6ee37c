#include "httplib_workarounds.h"

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>
#include <utility>

#include <arpa/inet.h>
#include <netinet/in.h>

#include <httplib.h>

#include "connection_pool.h"

namespace funnelras::http {
namespace {

// How long a refused request's unread body is read and dropped before the connection closes.
constexpr std::chrono::milliseconds kLinger{2000};

}  // namespace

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
        ConnectionPool::LingeringClose(kLinger);
        return false;
      });
}

void RefuseEncoding(httplib::Request& req, const std::string& coding) {
  const auto range = req.headers.equal_range("Accept-Encoding");
  for (auto it = range.first; it != range.second; ++it) {
    std::string& value = it->second;
    for (auto pos = value.find(coding); pos != std::string::npos; pos = value.find(coding, pos)) {
      value.replace(pos, coding.size(), coding.size(), 'x');
    }
  }
}

bool IsLoopback(const std::string& address) {
  in_addr v4{};
  if (inet_pton(AF_INET, address.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (inet_pton(AF_INET6, address.c_str(), &v6) != 1) return false;
  if (IN6_IS_ADDR_LOOPBACK(&v6)) return true;
  return IN6_IS_ADDR_V4MAPPED(&v6) && v6.s6_addr[12] == 127;
}

void LimitRanges(httplib::Request& req) {
  if (req.ranges.size() <= 1 && req.path.rfind("/api/", 0) != 0) return;
  // Both: the file handler answers 206 whenever the header is there.
  req.ranges.clear();
  req.headers.erase("Range");
}

}  // namespace funnelras::http

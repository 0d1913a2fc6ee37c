#include "sessions.h"

#include <algorithm>

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

#include "printable.h"

namespace funnelras::http {
namespace {

bool IsSessionName(const std::string& name) {
  if (name.empty() || name.size() > kMaxSessionLength) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
           c == '-' || c == '.' || c == '_' || c == '~';
  });
}

ProblemDetails BadHeader(const std::string& message) {
  const std::string text = std::string("header ") + kSessionHeader + ": " + message;
  return {400, "invalid-header", "", text, {{"", text}}};
}

}  // namespace

Sessions::Ticket::~Ticket() { sessions_->Leave(*this); }

std::optional<std::shared_ptr<const Sessions::Ticket>> Sessions::Enter(
    const httplib::Request& req, ProblemDetails* problem) {
  const std::size_t given = req.get_header_value_count(kSessionHeader);
  if (given == 0) return std::shared_ptr<const Ticket>();
  if (given > 1) {
    *problem = BadHeader("given more than once");
    return std::nullopt;
  }
  const std::string name = req.get_header_value(kSessionHeader);
  if (!IsSessionName(name)) {
    // Appended, not `"…" + std::string`: GCC 12 warns falsely (-Wrestrict) on that operator.
    std::string message(1, '"');
    message += Printable(name.substr(0, kMaxSessionLength + 1));
    message += "\" is not a session's name: 1 to " + std::to_string(kMaxSessionLength) +
               " letters, digits or - . _ ~";
    *problem = BadHeader(message);
    return std::nullopt;
  }
  auto ticket = std::make_shared<Ticket>(this, name);
  const std::lock_guard<std::mutex> lock(mutex_);
  ++entered_;
  Ticket*& latest = latest_[name];
  if (latest != nullptr) {
    latest->superseded_.store(true, std::memory_order_relaxed);
    ++superseded_;
  }
  latest = ticket.get();
  return std::shared_ptr<const Ticket>(std::move(ticket));
}

void Sessions::Leave(const Ticket& ticket) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = latest_.find(ticket.name_);
  if (it != latest_.end() && it->second == &ticket) latest_.erase(it);
}

nlohmann::json Sessions::Stats() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return {{"open", latest_.size()}, {"entered", entered_}, {"superseded", superseded_}};
}

}  // namespace funnelras::http

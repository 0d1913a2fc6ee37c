#pragma once
// Client bytes made safe to echo in a log line or a problem's detail.

#include <string>

namespace funnelras::http {

/// `text` with every byte outside printable ASCII written as %XX, so a decoded path holding
/// %0A cannot forge a log line.
std::string Printable(const std::string& text);

}  // namespace funnelras::http

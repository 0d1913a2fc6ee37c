#pragma once
// Writing what a subcommand produces: to a file, or to standard output.

#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>

namespace funnelras::cli {

/// Writes `body` to `path`, or to `out` when there is none; false after saying on `err` why
/// the file cannot be written.
bool WriteOutput(const std::optional<std::string>& path, std::string_view body, std::ostream& out,
                 std::ostream& err);

}  // namespace funnelras::cli

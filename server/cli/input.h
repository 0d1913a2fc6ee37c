#pragma once
// Reading what a subcommand is given, and saying what is wrong with it.

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "funnelras/error.h"
#include "funnelras/problem.h"

namespace funnelras::cli {

/// The bytes of `path` ("-": standard input), or nothing with `*error` saying why.
std::optional<std::string> ReadAll(const std::string& path, std::string* error);

/// One line per error: "SOURCE: POINTER: MESSAGE" (no pointer for the whole document).
void PrintErrors(std::ostream& err, const std::string& source,
                 const std::vector<FieldError>& errors);

/// "<stdin>" for "-", else `path`: where a message says the input came from.
std::string SourceName(const std::string& path);

/// The scenario at `path` ("-": standard input), decoded and made a Problem (checked once);
/// nothing after writing to `err` why it cannot be read or which fields are wrong.
std::optional<Problem> ReadProblem(const std::string& path, std::ostream& err);

}  // namespace funnelras::cli

#include "input.h"

#include <cerrno>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <system_error>

#include "funnelras/codec.h"

namespace funnelras::cli {

std::optional<std::string> ReadAll(const std::string& path, std::string* error) {
  if (path == "-") {
    std::ostringstream text;
    text << std::cin.rdbuf();
    return text.str();
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = "cannot open " + path + ": " + std::generic_category().message(errno);
    return std::nullopt;
  }
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) {
    *error = "cannot read " + path;
    return std::nullopt;
  }
  return text;
}

void PrintErrors(std::ostream& err, const std::string& source,
                 const std::vector<FieldError>& errors) {
  for (const auto& error : errors) {
    // An empty pointer is the whole document (e.g. a JSON syntax error).
    err << source << ": ";
    if (!error.pointer.empty()) err << error.pointer << ": ";
    err << error.message << "\n";
  }
}

std::string SourceName(const std::string& path) { return path == "-" ? "<stdin>" : path; }

std::optional<Problem> ReadProblem(const std::string& path, std::ostream& err) {
  std::string error;
  const auto text = ReadAll(path, &error);
  if (!text) {
    err << "funnelras: " << error << "\n";
    return std::nullopt;
  }
  try {
    return codec::ProblemFromJson(codec::ParseJson(*text));
  } catch (const ScenarioError& e) {
    PrintErrors(err, SourceName(path), e.errors());
    return std::nullopt;
  }
}

}  // namespace funnelras::cli

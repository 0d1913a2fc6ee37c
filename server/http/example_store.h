#pragma once
// The example scenarios served under /api/v1/examples: the *.json files of one directory,
// named by their stems.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>

namespace funnelras::http {

class ExampleStore {
 public:
  /// `dir` empty or missing: no examples.
  explicit ExampleStore(std::filesystem::path dir) : dir_(std::move(dir)) {}

  /// [{"name", "description", "file"}] sorted by name. A file that is not JSON still shows
  /// (with an empty description); fetching it tells what is wrong.
  nlohmann::json List() const;

  /// The text of the example `name`, or nothing when there is none. Only a file stem
  /// (letters, digits, '-', '_') names an example, so no name reaches outside the directory,
  /// and a file that is a link to one outside it is no example.
  std::optional<std::string> Find(const std::string& name) const;

 private:
  std::filesystem::path dir_;
};

}  // namespace funnelras::http

#include "example_store.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <system_error>
#include <vector>

#include "funnelras/codec.h"
#include "funnelras/error.h"

namespace funnelras::http {
namespace {

namespace fs = std::filesystem;

bool IsExampleName(const std::string& name) {
  if (name.empty() || name.size() > 128) return false;
  return std::all_of(name.begin(), name.end(),
                     [](unsigned char c) { return std::isalnum(c) != 0 || c == '-' || c == '_'; });
}

std::optional<std::string> ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

nlohmann::json ExampleStore::List() const {
  std::vector<fs::path> files;
  std::error_code ec;
  if (!dir_.empty() && fs::is_directory(dir_, ec)) {
    for (const auto& entry : fs::directory_iterator(dir_, ec)) {
      const fs::path& file = entry.path();
      if (entry.is_regular_file(ec) && file.extension() == ".json" &&
          IsExampleName(file.stem().string())) {
        files.push_back(file);
      }
    }
  }
  std::sort(files.begin(), files.end());
  nlohmann::json list = nlohmann::json::array();
  for (const auto& file : files) {
    std::string description;
    if (const auto text = ReadFile(file)) {
      try {
        const nlohmann::json doc = codec::ParseJson(*text);
        if (doc.is_object() && doc.contains("description") && doc["description"].is_string()) {
          description = doc["description"].get<std::string>();
        }
      } catch (const ScenarioError&) {
      }
    }
    list.push_back({{"name", file.stem().string()},
                    {"description", description},
                    {"file", file.filename().string()}});
  }
  return list;
}

std::optional<std::string> ExampleStore::Find(const std::string& name) const {
  if (!IsExampleName(name) || dir_.empty()) return std::nullopt;
  return ReadFile(dir_ / (name + ".json"));
}

}  // namespace funnelras::http

#include "json_body.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>
#include <utility>

#include "funnelras/codec.h"
#include "funnelras/error.h"

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

namespace funnelras::http {
namespace {

using Json = nlohmann::json;

std::string Lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

}  // namespace

bool IsJsonMediaType(const std::string& content_type) {
  std::string media = content_type.substr(0, content_type.find(';'));
  const auto first = media.find_first_not_of(" \t");
  const auto last = media.find_last_not_of(" \t");
  if (first == std::string::npos) return false;
  media = Lowercase(media.substr(first, last - first + 1));
  return media == "application/json";
}

std::optional<Json> ReadJsonBody(const httplib::Request& req, httplib::Response& res,
                                 const char* route) {
  const std::string type = req.get_header_value("Content-Type");
  if (!IsJsonMediaType(type)) {
    const std::string got = req.has_header("Content-Type") ? "\"" + type + "\"" : "no Content-Type";
    SendProblem(res, {415,
                      "unsupported-media-type",
                      "",
                      std::string("POST ") + route + " takes application/json, got " + got,
                      {}});
    return std::nullopt;
  }
  try {
    return codec::ParseJson(req.body);
  } catch (const ScenarioError& e) {
    SendProblem(res, {400, "invalid-json", "", e.what(), e.errors()});
    return std::nullopt;
  }
}

ProblemDetails UndecodableBody(std::exception_ptr error) {
  try {
    std::rethrow_exception(std::move(error));
  } catch (const ScenarioError& e) {
    return {422, "invalid-scenario", "", e.what(), e.errors()};
  } catch (const std::invalid_argument& e) {
    return {422, "invalid-scenario", "", e.what(), {{"", e.what()}}};
  } catch (const Json::exception& e) {
    return {422, "invalid-scenario", "", e.what(), {{"", e.what()}}};
  }
}

void SendJson(httplib::Response& res, const Json& body) {
  res.status = 200;
  res.set_content(body.dump(-1, ' ', false, Json::error_handler_t::replace), kJson);
}

void SendJsonText(httplib::Response& res, const std::string& text) {
  res.status = 200;
  res.set_content(text, kJson);
}

}  // namespace funnelras::http

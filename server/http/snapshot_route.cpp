#include "snapshot_route.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <exception>
#include <optional>
#include <utility>
#include <vector>

#include "funnelras/error.h"
#include "problem_details.h"
#ifdef FUNNELRAS_HAVE_RENDER
#include "funnelras/snapshot.h"
#include "json_body.h"
#include "request_limits.h"
#endif

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

namespace funnelras::http {

#ifdef FUNNELRAS_HAVE_RENDER

SnapshotRoute::SnapshotRoute(const ServerLimits& limits, const std::atomic<bool>& stopping)
    : limits_(limits), stopping_(stopping) {}

render::Renderer* SnapshotRoute::SharedRenderer(std::string* why) const {
  // One GL context for the server, created on the first snapshot; the renderer serialises
  // its calls (a context is current on one thread at a time). A failure is remembered: the
  // libraries will not appear while the server runs.
  std::lock_guard<std::mutex> lock(renderer_mutex_);
  if (!renderer_ && renderer_error_.empty()) {
    try {
      renderer_ = std::make_unique<render::Renderer>(render::GlBackend::kAuto);
    } catch (const render::RenderError& e) {
      renderer_error_ = e.what();
    }
  }
  *why = renderer_error_;
  return renderer_.get();
}

void SnapshotRoute::Answer(const httplib::Request& req, httplib::Response& res) const {
  const RequestBudget budget(limits_, stopping_);
  const std::optional<nlohmann::json> body = ReadJsonBody(req, res, "/api/v1/snapshot");
  if (!body) return;
  const nlohmann::json& doc = *body;
  const bool wrapped = doc.is_object() && doc.contains("scenario");
  const std::string scenario_at = wrapped ? "/scenario" : "";
  if (auto errors = SizeErrors(wrapped ? doc["scenario"] : doc, limits_); !errors.empty()) {
    SendProblem(res, {422, "limit-exceeded", "", errors.front().message,
                      Prefixed(scenario_at, std::move(errors))});
    return;
  }
  snapshot::Request request;
  try {
    request = snapshot::DecodeRequest(doc);
  } catch (...) {
    ProblemDetails problem = UndecodableBody(std::current_exception());
    // Options alone wrong (a size over 4096, say): the problem says so; otherwise the
    // scenario or the result is.
    const bool options_only =
        std::all_of(problem.errors.begin(), problem.errors.end(),
                    [](const FieldError& f) { return f.pointer.rfind("/options", 0) == 0; });
    if (options_only) problem.type = "invalid-options";
    SendProblem(res, problem);
    return;
  }
  if (!request.result) {
    request.result = SynthesizeWithinLimits(*request.problem, limits_,
                                            budget.Leaving(std::chrono::milliseconds(0)),
                                            scenario_at, res);
    if (!request.result) return;
  }
  std::string why;
  render::Renderer* renderer = SharedRenderer(&why);
  if (renderer == nullptr) {
    SendProblem(res, {503, "renderer-unavailable", "Renderer unavailable",
                      "this server cannot create an off-screen OpenGL context: " + why, {}});
    return;
  }
  std::vector<std::uint8_t> png;
  try {
    png = render::EncodePng(renderer->Render(*request.problem, *request.result, request.options));
  } catch (const ScenarioError& e) {
    SendProblem(res, {422, "invalid-options", "", e.what(), e.errors()});
    return;
  } catch (const render::RenderError& e) {
    SendProblem(res, {500, "render-failed", "", std::string("rendering failed: ") + e.what(), {}});
    return;
  }
  res.status = 200;
  res.set_content(std::string(png.begin(), png.end()), "image/png");
}

#else

SnapshotRoute::SnapshotRoute(const ServerLimits&, const std::atomic<bool>&) {}

void SnapshotRoute::Answer(const httplib::Request&, httplib::Response& res) const {
  // This build has no off-screen renderer (FUNNELRAS_BUILD_RENDER=OFF).
  SendProblem(res, {501,
                    "renderer-not-built",
                    "Renderer not built",
                    "renderer not built: this server has no off-screen renderer, so POST "
                    "/api/v1/snapshot cannot draw a PNG",
                    {}});
}

#endif

}  // namespace funnelras::http

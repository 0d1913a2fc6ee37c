#include "snapshot_route.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <exception>
#include <optional>
#include <string>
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

namespace {

// A 503 naming the budget: the picture cannot be drawn within it.
void SendOverBudget(httplib::Response& res, const RequestBudget& budget, const std::string& why) {
  SendProblem(res, {503, "budget-exceeded", "",
                    "the snapshot cannot be drawn within the wall-clock budget of " +
                        std::to_string(budget.total().count()) +
                        " ms per request (--budget-ms): " + why,
                    {}});
}

}  // namespace

void SnapshotRoute::Answer(const httplib::Request& req, httplib::Response& res) const {
  // The budget covers the whole answer: parsing, synthesis, drawing and the PNG.
  const RequestBudget budget(limits_, stopping_);
  const std::optional<nlohmann::json> body = ReadJsonBody(req, res, "/api/v1/snapshot");
  if (!body) return;
  const nlohmann::json& doc = *body;
  const std::string scenario_at = ScenarioPointer(doc);
  if (RefusedOverSizeLimits(doc, limits_, res)) return;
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
  // A request over the work limits is refused as such, whether or not this server can draw.
  if (!request.result && RefusedOverWorkLimits(*request.problem, limits_, scenario_at, res)) return;
  std::string why;
  render::Renderer* renderer = SharedRenderer(&why);
  if (renderer == nullptr) {
    SendProblem(res, {503, "renderer-unavailable", "Renderer unavailable",
                      "this server cannot create an off-screen OpenGL context: " + why, {}});
    return;
  }
  // Kept from the budget for the drawing and its PNG (about a tenth of the drawing), from
  // what this renderer's draws have taken; the drawing, once begun, cannot be cut short.
  const int width = request.options.width, height = request.options.height;
  const std::chrono::milliseconds drawing = renderer->ExpectedDuration(width, height) * 9 / 8;
  const std::string size = std::to_string(width) + " × " + std::to_string(height);
  if (budget.left() < drawing) {
    SendOverBudget(res, budget,
                   "drawing " + size + " pixels takes about " + std::to_string(drawing.count()) +
                       " ms here and " + std::to_string(std::max<long>(0, budget.left().count())) +
                       " ms are left; ask for a smaller image");
    return;
  }
  if (!request.result) {
    request.result = SynthesizeWithinLimits(*request.problem, limits_, budget.Leaving(drawing),
                                            scenario_at, res);
    if (!request.result) return;
  }
  std::vector<std::uint8_t> png;
  try {
    // The drawing begins only while three quarters of its expected time are left (synthesis
    // may end a little past its own deadline).
    std::optional<render::Image> image = renderer->Render(
        *request.problem, *request.result, request.options, budget.Leaving(drawing * 3 / 4));
    if (!image) {
      SendOverBudget(res, budget,
                     "the budget ran out before the drawing of " + size + " pixels could begin");
      return;
    }
    png = render::EncodePng(*image);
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

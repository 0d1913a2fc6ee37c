#include "map_route.h"

#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "funnelras/error.h"
#include "funnelras/map_json.h"
#include "funnelras/map_sweep.h"
#include "job_routes.h"
#include "problem_details.h"

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

namespace funnelras::http {

namespace {

using Json = nlohmann::json;

// What the body asks for beside the scenario.
struct MapRequest {
  int grid = 0;
  int components[2] = {0, 1};
  int cell_budget_ms = 250;
};

// @throws ScenarioError naming each bad field.
MapRequest DecodeMapRequest(const Json& body) {
  FieldErrors errors;
  MapRequest request;
  if (!body.contains("grid")) errors.Add("/grid", "required: N, for an N × N grid of cells");
  for (const auto& [key, value] : body.items()) {
    const std::string at = JsonPointerAppend("", key);
    if (key == "scenario") continue;
    if (key == "grid") {
      const auto n = WholeIn(value, 1, kMaxMapGrid);
      if (n) {
        request.grid = *n;
      } else {
        errors.Add(at, "expected a whole number from 1 to " + std::to_string(kMaxMapGrid));
      }
    } else if (key == "components") {
      if (!value.is_array() || value.size() != 2) {
        errors.Add(at, "expected two component indices [i, j] (from 0)");
        continue;
      }
      for (std::size_t k = 0; k < 2; ++k) {
        const auto i = WholeIn(value[k], 0, 63);
        if (i) {
          request.components[k] = *i;
        } else {
          errors.Add(JsonPointerAppend(at, std::to_string(k)), "expected a component index from 0");
        }
      }
      if (value[0] == value[1]) errors.Add(at, "the two components must differ");
    } else if (key == "cell_budget_ms") {
      const auto ms = WholeIn(value, 1, kMaxCellBudgetMs);
      if (ms) {
        request.cell_budget_ms = *ms;
      } else {
        errors.Add(at, "expected a whole number of ms from 1 to " + std::to_string(kMaxCellBudgetMs));
      }
    } else {
      errors.Add(at, "unknown field (expected scenario, grid, components, cell_budget_ms)");
    }
  }
  errors.ThrowIfAny();
  return request;
}

}  // namespace

void MapRoute::Answer(const httplib::Request& req, httplib::Response& res) const {
  const std::optional<Json> body = ReadJobBody(req, res, "/api/v1/map", limits_);
  if (!body) return;
  MapRequest request;
  try {
    request = DecodeMapRequest(*body);
  } catch (const ScenarioError& e) {
    SendProblem(res, {422, "invalid-options", "", e.what(), e.errors()});
    return;
  }
  const std::shared_ptr<const Problem> problem = JobProblem(*body, limits_, res);
  if (!problem) return;
  const int constrained = problem->model().constrained_size();
  for (std::size_t k = 0; k < 2; ++k) {
    if (request.components[k] >= constrained) {
      SendProblem(res, {422, "invalid-options", "", "no such component",
                        {{"/components/" + std::to_string(k),
                          "the model has " + std::to_string(constrained) +
                              " constrained components (0 to " + std::to_string(constrained - 1) +
                              ")"}}});
      return;
    }
  }
  if (problem->scenario().starts.empty()) {
    SendProblem(res, {422, "invalid-scenario", "", "no start",
                      {{"/scenario/starts",
                        "needs a start: the components off the grid come from the first"}}});
    return;
  }
  const sweep::MapGrid grid =
      sweep::MakeGrid(*problem, request.grid, request.components[0], request.components[1]);
  auto options = std::make_shared<sweep::SweepOptions>();
  options->cell_budget = std::chrono::milliseconds(request.cell_budget_ms);
  options->threads = 1;  // the job holds one CPU slot
  const std::optional<std::string> id = jobs_.Submit(
      "map", grid.cell_count(), [problem, grid, options](JobControl& control) {
        sweep::SweepOptions run = *options;
        run.cancel = &control.cancel;
        run.on_progress = control.progress;
        const std::vector<sweep::MapCell> cells = sweep::Sweep(*problem, grid, run);
        std::vector<sweep::MapJson> json;
        json.reserve(cells.size());
        for (const sweep::MapCell& cell : cells) json.push_back(sweep::CellToJson(cell));
        return sweep::WriteMapJson(sweep::MapHeader(*problem, grid, run), json);
      });
  SendSubmitted(jobs_, id, res);
}

}  // namespace funnelras::http

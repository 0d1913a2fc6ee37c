// Scenario values to scenario documents (funnel-ras/1), every parameter written out.

#include <stdexcept>
#include <string>

#include "encode.h"
#include "funnelras/codec.h"
#include "models.h"
#include "params.h"

namespace funnelras::codec {
namespace {

using internal::EncodeVector;
using internal::Finite;
using nlohmann::json;

json EncodeShape(const Obstacle& obstacle) {
  json out = {{"id", obstacle.id}};
  if (obstacle.shape == nullptr) {
    throw std::logic_error("codec: obstacle \"" + obstacle.id + "\" has no shape");
  }
  switch (obstacle.shape->kind()) {
    case ShapeKind::kBox: {
      const auto& box = dynamic_cast<const BoxShape&>(*obstacle.shape).box();
      out["shape"] = "box";
      out["lower"] = EncodeVector(box.lower, "obstacle bound");
      out["upper"] = EncodeVector(box.upper, "obstacle bound");
      break;
    }
    case ShapeKind::kBall: {
      const auto& ball = dynamic_cast<const BallShape&>(*obstacle.shape);
      out["shape"] = "ball";
      out["center"] = EncodeVector(ball.center(), "ball center");
      out["radius"] = Finite(ball.radius(), "ball radius");
      break;
    }
    case ShapeKind::kPolygon: {
      const auto& polygon = dynamic_cast<const PolygonShape&>(*obstacle.shape);
      out["shape"] = "polygon";
      json vertices = json::array();
      for (const auto& vertex : polygon.vertices()) {
        vertices.push_back(
            {Finite(vertex.x(), "polygon vertex"), Finite(vertex.y(), "polygon vertex")});
      }
      out["vertices"] = std::move(vertices);
      break;
    }
  }
  return out;
}

}  // namespace

nlohmann::json ScenarioToJson(const Scenario& scenario) {
  json model = {{"kind", scenario.model.kind}};
  const ModelKindInfo* info = internal::FindKind(scenario.model.kind);
  if (info == nullptr) {
    throw std::logic_error("codec: unknown model kind \"" + scenario.model.kind + "\"");
  }
  if (info->has_dimension) model["dimension"] = scenario.model.dimension;
  for (const auto& parameter : info->parameters) {
    double number = parameter.default_value;
    for (const auto& [name, given] : scenario.model.parameters) {
      if (name == parameter.name) number = given;
    }
    model[parameter.name] = Finite(number, "model parameter");
  }

  json target = {{"lower", EncodeVector(scenario.target.box.lower, "target bound")},
                 {"upper", EncodeVector(scenario.target.box.upper, "target bound")}};
  if (scenario.target.eta) target["eta"] = EncodeVector(*scenario.target.eta, "eta");

  json obstacles = json::array();
  for (const auto& obstacle : scenario.obstacles) obstacles.push_back(EncodeShape(obstacle));
  json starts = json::array();
  for (const auto& start : scenario.starts) starts.push_back(EncodeVector(start, "start"));

  return {{"format", kScenarioFormat},
          {"name", scenario.name},
          {"description", scenario.description},
          {"model", std::move(model)},
          {"state_space",
           {{"lower", EncodeVector(scenario.state_space.lower, "state space bound")},
            {"upper", EncodeVector(scenario.state_space.upper, "state space bound")}}},
          {"target", std::move(target)},
          {"obstacles", std::move(obstacles)},
          {"starts", std::move(starts)},
          {"params", internal::EncodeParams(scenario.params)}};
}

}  // namespace funnelras::codec

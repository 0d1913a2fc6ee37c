// The codec: every bad scenario is refused with the pointer of its field, every good one
// survives a round trip, and no result is ever written with NaN or infinity.

#include "funnelras/codec.h"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <limits>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "funnelras/http_server.h"
#include "funnelras/param_table.h"
#include "funnelras/synthesize.h"
#include "test_util.h"

namespace funnelras::codec {
namespace {

using nlohmann::json;

// A small valid arena: Task 1 with a disc added so both shapes are present.
json BaseScenario() {
  return json::parse(R"({
    "format": "funnel-ras/1",
    "name": "base",
    "model": {"kind": "omnidirectional"},
    "state_space": {"lower": [0, 0], "upper": [5, 5]},
    "target": {"lower": [4.0, 3.5], "upper": [4.5, 4.0]},
    "obstacles": [
      {"id": "block", "shape": "box", "lower": [2.0, 2.5], "upper": [3.0, 3.5]},
      {"id": "disc", "shape": "ball", "center": [1.0, 4.0], "radius": 0.3}
    ],
    "starts": [[1.0, 2.0, 0.0]]
  })");
}

// The same arena for a 3-D single integrator.
json Base3d() {
  return json::parse(R"({
    "model": {"kind": "single_integrator", "dimension": 3},
    "state_space": {"lower": [0, 0, 0], "upper": [5, 5, 5]},
    "target": {"lower": [4, 4, 4], "upper": [4.5, 4.5, 4.5]},
    "obstacles": [],
    "starts": [[1, 1, 1]]
  })");
}

std::vector<FieldError> DecodeErrors(const json& document) {
  try {
    ScenarioFromJson(document);
  } catch (const ScenarioError& e) {
    return e.errors();
  }
  return {};
}

std::string Listing(const std::vector<FieldError>& errors) {
  std::ostringstream out;
  for (const auto& error : errors)
    out << "  \"" << error.pointer << "\": " << error.message << "\n";
  return errors.empty() ? "  (no errors: the scenario was accepted)\n" : out.str();
}

const FieldError* FindPointer(const std::vector<FieldError>& errors, const std::string& pointer) {
  for (const auto& error : errors) {
    if (error.pointer == pointer) return &error;
  }
  return nullptr;
}

std::string Lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

struct BadCase {
  const char* name;
  std::function<void(json&)> mutate;
  const char* pointer;
  const char* message;  // a piece the message must contain (case-insensitive), may be ""
  std::function<json()> base = BaseScenario;
};

// Names the case in test listings instead of dumping its bytes.
void PrintTo(const BadCase& c, std::ostream* out) {
  *out << c.name << " at \"" << c.pointer << "\"";
}

std::vector<BadCase> BadCases() {
  using P = json::json_pointer;
  return {
      {"WrongFormat", [](json& j) { j["format"] = "funnel-ras/2"; }, "/format", "funnel-ras/1"},
      {"FormatNotString", [](json& j) { j["format"] = 1; }, "/format",
       "expected a string, got number"},
      {"UnknownTopLevelField", [](json& j) { j["colour"] = "red"; }, "/colour", "unknown field"},
      {"UnknownParam", [](json& j) { j[P("/params/funnel/rh0")] = 1.0; }, "/params/funnel/rh0",
       "unknown field"},
      {"NaNString", [](json& j) { j[P("/params/adaptation/mu")] = "NaN"; }, "/params/adaptation/mu",
       "expected a number, got string"},
      {"OverflowString", [](json& j) { j[P("/params/funnel/decay")] = "1e400"; },
       "/params/funnel/decay", "expected a number, got string"},
      {"InfinityString", [](json& j) { j[P("/obstacles/1/radius")] = "Infinity"; },
       "/obstacles/1/radius", "expected a number"},
      {"NegativeRadius", [](json& j) { j[P("/obstacles/1/radius")] = -0.3; }, "/obstacles/1/radius",
       "positive"},
      {"ZeroRadius", [](json& j) { j[P("/obstacles/1/radius")] = 0; }, "/obstacles/1/radius",
       "positive"},
      {"MissingRadius", [](json& j) { j["obstacles"][1].erase("radius"); }, "/obstacles/1/radius",
       "missing"},
      {"StartTooShort",
       [](json& j) {
         j[P("/starts/0")] = {1.0, 2.0};
       },
       "/starts/0", "expected 3 numbers"},
      {"StartNotArray", [](json& j) { j[P("/starts/0")] = "here"; }, "/starts/0", "got string"},
      {"StartElementNull", [](json& j) { j[P("/starts/0/2")] = nullptr; }, "/starts/0/2",
       "expected a number, got null"},
      {"StateSpaceElementString", [](json& j) { j[P("/state_space/lower/1")] = "0"; },
       "/state_space/lower/1", "expected a number, got string"},
      {"HugeArrayWrongLength",
       [](json& j) { j[P("/state_space/upper")] = std::vector<double>(100000, 5.0); },
       "/state_space/upper", "expected 2 numbers"},
      {"PolygonIn3d",
       [](json& j) {
         j["obstacles"] =
             json::array({{{"shape", "polygon"}, {"vertices", {{1, 1}, {2, 1}, {2, 2}}}}});
       },
       "/obstacles/0/shape", "2-D", Base3d},
      {"DuplicateObstacleIds", [](json& j) { j[P("/obstacles/1/id")] = "block"; },
       "/obstacles/1/id", "duplicate"},
      {"DefaultIdCollision",
       [](json& j) {
         j[P("/obstacles/0/id")] = "obstacle-1";
         j["obstacles"][1].erase("id");
       },
       "/obstacles/1", "duplicate"},
      {"EmptyId", [](json& j) { j[P("/obstacles/0/id")] = ""; }, "/obstacles/0/id", "empty"},
      {"EmptyTarget",
       [](json& j) {
         j[P("/target/upper")] = {4.0, 3.5};
       },
       "/target/upper/0", ""},
      {"TargetOutsideStateSpace",
       [](json& j) {
         j[P("/target/lower")] = {5.5, 3.5};
         j[P("/target/upper")] = {6.0, 4.0};
       },
       "/target", "inside the state space"},
      {"FractionalMaxIterations", [](json& j) { j[P("/params/algorithm/max_iterations")] = 2.5; },
       "/params/algorithm/max_iterations", "expected an integer, got 2.5"},
      {"NegativeMaxIterations", [](json& j) { j[P("/params/algorithm/max_iterations")] = -1; },
       "/params/algorithm/max_iterations", "negative"},
      {"HugeMaxIterations", [](json& j) { j[P("/params/algorithm/max_iterations")] = 1e10; },
       "/params/algorithm/max_iterations", "at most"},
      {"NegativeRestarts", [](json& j) { j[P("/params/algorithm/restarts")] = -1; },
       "/params/algorithm/restarts", "negative"},
      {"NegativeSeed", [](json& j) { j[P("/params/algorithm/seed")] = -1; },
       "/params/algorithm/seed", "negative"},
      {"FractionalSeed", [](json& j) { j[P("/params/algorithm/seed")] = 1.5; },
       "/params/algorithm/seed", "integer"},
      {"SeedString", [](json& j) { j[P("/params/algorithm/seed")] = "1"; },
       "/params/algorithm/seed", "expected an integer, got string"},
      {"UnknownStrategy", [](json& j) { j[P("/params/algorithm/strategy")] = "greedy"; },
       "/params/algorithm/strategy", "paper"},
      {"NullHorizon", [](json& j) { j[P("/params/algorithm/horizon")] = nullptr; },
       "/params/algorithm/horizon", "expected a number, got null"},
      {"ZeroHorizon", [](json& j) { j[P("/params/algorithm/horizon")] = 0; },
       "/params/algorithm/horizon", "positive"},
      {"BoolForNumber", [](json& j) { j[P("/params/controller/gain")] = true; },
       "/params/controller/gain", "expected a number, got boolean"},
      {"GroupNotObject", [](json& j) { j[P("/params/funnel")] = 3; }, "/params/funnel", "object"},
      {"PaperMu", [](json& j) { j[P("/params/adaptation/mu")] = 10.0; }, "/params/adaptation/mu",
       "erratum 3"},
      {"RhoInfTooLarge", [](json& j) { j[P("/params/funnel/rho_inf")] = 0.5; },
       "/params/funnel/rho_inf", ""},
      {"UnknownModelKind", [](json& j) { j[P("/model/kind")] = "unicycle"; }, "/model/kind",
       "omnidirectional"},
      {"MissingModel", [](json& j) { j.erase("model"); }, "/model", "missing"},
      {"DimensionOnFixedModel", [](json& j) { j[P("/model/dimension")] = 2; }, "/model/dimension",
       "unknown field"},
      {"ZeroDimension", [](json& j) { j[P("/model/dimension")] = 0; }, "/model/dimension",
       "at least 1", Base3d},
      {"HugeDimension", [](json& j) { j[P("/model/dimension")] = 65; }, "/model/dimension",
       "at most 64", Base3d},
      {"MissingDimension", [](json& j) { j["model"].erase("dimension"); }, "/model/dimension",
       "missing", Base3d},
      {"CurrentParameterString",
       [](json& j) {
         j["model"] = {{"kind", "omnidirectional_current"}, {"current_x", "fast"}};
       },
       "/model/current_x", "expected a number, got string"},
      {"CurrentUnknownParameter",
       [](json& j) {
         j["model"] = {{"kind", "omnidirectional_current"}, {"wind", 1.0}};
       },
       "/model/wind", "unknown field"},
      {"MissingStarts", [](json& j) { j.erase("starts"); }, "/starts", "missing"},
      {"EmptyStarts", [](json& j) { j["starts"] = json::array(); }, "/starts", "at least one"},
      {"UnknownShape", [](json& j) { j[P("/obstacles/0/shape")] = "cone"; }, "/obstacles/0/shape",
       "box, ball, polygon"},
      {"MissingShape", [](json& j) { j["obstacles"][0].erase("shape"); }, "/obstacles/0/shape",
       "missing"},
      {"InvertedBox", [](json& j) { j[P("/obstacles/0/upper/0")] = 1.0; }, "/obstacles/0/upper/0",
       "greater than lower"},
      {"FieldOfAnotherShape", [](json& j) { j[P("/obstacles/0/radius")] = 1.0; },
       "/obstacles/0/radius", "unknown field"},
      {"NonConvexPolygon",
       [](json& j) {
         j["obstacles"][0] = {{"id", "arrow"},
                              {"shape", "polygon"},
                              {"vertices", {{2, 2}, {3, 2}, {2.5, 2.2}, {3, 3}, {2, 3}}}};
       },
       "/obstacles/0", ""},
      {"PolygonVertexLength",
       [](json& j) {
         j["obstacles"][0] = {{"shape", "polygon"},
                              {"vertices", {{2, 2}, {3, 2, 0}, {3, 3}, {2, 3}}}};
       },
       "/obstacles/0/vertices/1", "expected 2 numbers"},
      {"PolygonTwoVertices",
       [](json& j) {
         j["obstacles"][0] = {{"shape", "polygon"}, {"vertices", {{2, 2}, {3, 2}}}};
       },
       "/obstacles/0/vertices", "at least 3"},
      {"EtaWrongLength", [](json& j) { j[P("/target/eta")] = {4.25}; }, "/target/eta",
       "expected 2 numbers"},
      {"EtaOutsideTarget",
       [](json& j) {
         j[P("/target/eta")] = {4.0, 3.75};
       },
       "/target/eta", "interior"},
      {"MissingTargetBound", [](json& j) { j["target"].erase("lower"); }, "/target/lower",
       "missing"},
      {"NameNotString", [](json& j) { j["name"] = 7; }, "/name", "expected a string"},
      {"ObstaclesNotArray", [](json& j) { j["obstacles"] = json::object(); }, "/obstacles",
       "expected an array"},
      {"ObstacleNotObject", [](json& j) { j[P("/obstacles/1")] = 3; }, "/obstacles/1", "object"},
      {"EscapedUnknownKey", [](json& j) { j["a/b~c"] = 1; }, "/a~1b~0c", "unknown field"},
      {"ScenarioNotObject",
       [](json& j) {
         j = json::array({1, 2});
       },
       "", "object"},
  };
}

class BadScenario : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadScenario, NamesTheField) {
  const BadCase& c = GetParam();
  json document = c.base();
  c.mutate(document);
  const auto errors = DecodeErrors(document);
  const FieldError* error = FindPointer(errors, c.pointer);
  ASSERT_NE(error, nullptr) << "no error at \"" << c.pointer << "\"; got:\n" << Listing(errors);
  EXPECT_NE(Lower(error->message).find(Lower(c.message)), std::string::npos)
      << "message at " << c.pointer << ": " << error->message;
  EXPECT_FALSE(error->message.empty());
}

INSTANTIATE_TEST_SUITE_P(Codec, BadScenario, ::testing::ValuesIn(BadCases()),
                         [](const ::testing::TestParamInfo<BadCase>& test) {
                           return std::string(test.param.name);
                         });

TEST(Codec, StrategiesAndRobotRadius) {
  json document = BaseScenario();
  document["params"]["robot"]["radius"] = 0.2;
  document["params"]["algorithm"]["strategy"] = "search";
  const Scenario s = ScenarioFromJson(document);
  EXPECT_DOUBLE_EQ(s.params.robot.radius, 0.2);
  EXPECT_EQ(s.params.algorithm.strategy, Strategy::kSearch);
  const json encoded = ScenarioToJson(s);
  EXPECT_DOUBLE_EQ(encoded["params"]["robot"]["radius"].get<double>(), 0.2);
  EXPECT_EQ(encoded["params"]["algorithm"]["strategy"], "search");
  // A point robot writes no robot group, so the paper's examples round-trip unchanged.
  EXPECT_FALSE(ScenarioToJson(ScenarioFromJson(BaseScenario()))["params"].contains("robot"));

  document["params"]["robot"]["radius"] = -1.0;
  auto errors = DecodeErrors(document);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().pointer, "/params/robot/radius");
  document["params"]["robot"] = {{"radius", 0.1}, {"size", 2}};
  errors = DecodeErrors(document);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().pointer, "/params/robot/size");
  document["params"].erase("robot");
  document["params"]["algorithm"]["strategy"] = "greedy";
  errors = DecodeErrors(document);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().pointer, "/params/algorithm/strategy");
}

TEST(Codec, ClearanceRoundTripsAndTheResultStatesItsTolerances) {
  json document = BaseScenario();
  // The default (a thousandth of the arena) writes no verify group.
  EXPECT_FALSE(ScenarioToJson(ScenarioFromJson(document))["params"].contains("verify"));
  document["params"]["verify"]["clearance"] = 0.02;
  const Scenario s = ScenarioFromJson(document);
  ASSERT_TRUE(s.params.verify.clearance.has_value());
  EXPECT_DOUBLE_EQ(*s.params.verify.clearance, 0.02);
  EXPECT_DOUBLE_EQ(ScenarioToJson(s)["params"]["verify"]["clearance"].get<double>(), 0.02);
  document["params"]["verify"]["clearance"] = 0;  // allowed: a touch is still a hit
  EXPECT_TRUE(DecodeErrors(document).empty());
  for (const json& bad : {json(-0.1), json("wide"), json(nullptr)}) {
    document["params"]["verify"]["clearance"] = bad;
    const auto errors = DecodeErrors(document);
    ASSERT_FALSE(errors.empty()) << bad;
    EXPECT_EQ(errors.front().pointer, "/params/verify/clearance") << bad;
  }
  document["params"]["verify"] = {{"margin", 1}};
  auto errors = DecodeErrors(document);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().pointer, "/params/verify/margin");

  // Every run states how far its clearance and its drawn path may be from the truth.
  const Scenario fig = funnelras::testing::PaperFig();
  const json result = ResultToJson(fig, Synthesize(fig));
  for (const auto& run : result["runs"]) {
    EXPECT_DOUBLE_EQ(run["metrics"]["clearance_tolerance"].get<double>(), 5e-4);
    const double drawn = run["trajectory"]["tolerance"].get<double>();
    EXPECT_GT(drawn, 0.0);
    EXPECT_LE(drawn, 2.5e-4 * 5.0 + 1e-5);
    EXPECT_LT(drawn, run["metrics"]["min_clearance"].get<double>());
  }
}

TEST(Codec, InputLimitRoundTripsAndIsReportedPerRun) {
  json document = BaseScenario();
  EXPECT_FALSE(ScenarioToJson(ScenarioFromJson(document))["params"]["controller"].contains(
      "input_limit"));
  document["params"]["controller"]["input_limit"] = 40.0;
  const Scenario s = ScenarioFromJson(document);
  EXPECT_DOUBLE_EQ(s.params.controller.input_limit, 40.0);
  EXPECT_DOUBLE_EQ(ScenarioToJson(s)["params"]["controller"]["input_limit"].get<double>(), 40.0);

  SynthesisResult result;
  RunResult run;
  run.start = s.starts[0];
  run.status = RunStatus::kFailed;
  run.reason = "no controller keeps the input under the limit";
  run.input_limit = InputLimitReport{40.0, false, 52.5, {0.016, 0.4}, 20, 18};
  result.runs.push_back(run);
  const json encoded = ResultToJson(s, result)["runs"][0]["input_limit"];
  EXPECT_EQ(encoded["met"], false);
  EXPECT_DOUBLE_EQ(encoded["peak"].get<double>(), 52.5);
  EXPECT_DOUBLE_EQ(encoded["smoothness"].get<double>(), 0.016);
  EXPECT_DOUBLE_EQ(encoded["margin_time"].get<double>(), 0.4);
  EXPECT_EQ(encoded["tried"], 20);
  EXPECT_EQ(encoded["succeeded"], 18);

  document["params"]["controller"]["input_limit"] = -3;
  const auto errors = DecodeErrors(document);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().pointer, "/params/controller/input_limit");
}

TEST(Codec, BaseScenariosAreValid) {
  EXPECT_TRUE(DecodeErrors(BaseScenario()).empty()) << Listing(DecodeErrors(BaseScenario()));
  EXPECT_TRUE(DecodeErrors(Base3d()).empty()) << Listing(DecodeErrors(Base3d()));
}

TEST(Codec, CollectsEveryStructuralError) {
  json document = BaseScenario();
  document["format"] = "v0";
  document["params"] = {{"adaptation", {{"mu", "NaN"}}}, {"algorithm", {{"seed", -3}}}};
  document["starts"] = {{1.0, 2.0, 0.0}, {1.0}};
  document["obstacles"][1]["radius"] = -1;
  // An unknown field of the model must not hide the size checks that need the model.
  document["model"]["wheels"] = 3;
  const auto errors = DecodeErrors(document);
  for (const char* pointer : {"/format", "/params/adaptation/mu", "/params/algorithm/seed",
                              "/starts/1", "/obstacles/1/radius", "/model/wheels"}) {
    EXPECT_NE(FindPointer(errors, pointer), nullptr) << pointer << "\n" << Listing(errors);
  }
  EXPECT_EQ(errors.size(), 6u) << Listing(errors);
}

TEST(Codec, HugeWrongArrayGivesOneError) {
  json document = BaseScenario();
  document["starts"][0] = std::vector<double>(100000, 1.0);
  const auto errors = DecodeErrors(document);
  ASSERT_EQ(errors.size(), 1u) << Listing(errors);
  EXPECT_EQ(errors[0].pointer, "/starts/0");
}

TEST(Codec, ManyBadEntriesAreCapped) {
  json document = BaseScenario();
  document["starts"] = json::array();
  for (int k = 0; k < 5000; ++k) document["starts"].push_back("bad");
  const auto errors = DecodeErrors(document);
  EXPECT_GT(errors.size(), 10u);
  EXPECT_LE(errors.size(), 201u);
  EXPECT_EQ(errors.back().pointer, "");
}

TEST(Codec, NonFiniteNumbersBuiltInCodeAreRefused) {
  json document = BaseScenario();
  document["params"]["adaptation"]["mu"] = std::numeric_limits<double>::quiet_NaN();
  document["state_space"]["upper"][0] = std::numeric_limits<double>::infinity();
  const auto errors = DecodeErrors(document);
  EXPECT_NE(FindPointer(errors, "/params/adaptation/mu"), nullptr) << Listing(errors);
  EXPECT_NE(FindPointer(errors, "/state_space/upper/0"), nullptr) << Listing(errors);
}

TEST(Codec, IntegralFloatsCountAsIntegers) {
  json document = BaseScenario();
  // 7.0 is a float, 3 built in code a signed integer, the seed an unsigned one.
  document["params"]["algorithm"] = {
      {"max_iterations", 7.0}, {"restarts", std::int64_t{3}}, {"seed", 18446744073709551615u}};
  ASSERT_TRUE(document["params"]["algorithm"]["restarts"].is_number_integer());
  const Scenario scenario = ScenarioFromJson(document);
  EXPECT_EQ(scenario.params.algorithm.max_iterations, 7);
  EXPECT_EQ(scenario.params.algorithm.restarts, 3);
  EXPECT_EQ(scenario.params.algorithm.seed, 18446744073709551615u);
}

TEST(Codec, DefaultsAreFilled) {
  json document = BaseScenario();
  document.erase("format");
  document.erase("name");
  document["obstacles"][0].erase("id");
  const Scenario scenario = ScenarioFromJson(document);
  EXPECT_EQ(scenario.name, "");
  EXPECT_EQ(scenario.obstacles[0].id, "obstacle-0");
  EXPECT_EQ(scenario.obstacles[1].id, "disc");
  EXPECT_FALSE(scenario.target.eta.has_value());

  const Params defaults;
  const json params = ScenarioToJson(scenario)["params"];
  EXPECT_DOUBLE_EQ(params["funnel"]["rho0"], defaults.funnel.rho0);
  EXPECT_DOUBLE_EQ(params["funnel"]["rho_inf"], defaults.funnel.rho_inf);
  EXPECT_DOUBLE_EQ(params["funnel"]["decay"], defaults.funnel.decay);
  EXPECT_DOUBLE_EQ(params["controller"]["gain"], defaults.controller.gain);
  EXPECT_DOUBLE_EQ(params["circumvent"]["smoothness"], defaults.circumvent.smoothness);
  EXPECT_DOUBLE_EQ(params["circumvent"]["margin_height"], defaults.circumvent.margin_height);
  EXPECT_DOUBLE_EQ(params["circumvent"]["margin_time"], defaults.circumvent.margin_time);
  EXPECT_DOUBLE_EQ(params["adaptation"]["mu"], defaults.adaptation.mu);
  EXPECT_DOUBLE_EQ(params["adaptation"]["kappa"], defaults.adaptation.kappa);
  EXPECT_DOUBLE_EQ(params["adaptation"]["theta0"], defaults.adaptation.theta0);
  EXPECT_DOUBLE_EQ(params["adaptation"]["sign_sharpness"], defaults.adaptation.sign_sharpness);
  EXPECT_DOUBLE_EQ(params["smooth_max"]["nu"], defaults.smooth_max.nu);
  EXPECT_EQ(params["algorithm"]["strategy"], "search");
  EXPECT_EQ(params["algorithm"]["max_iterations"], defaults.algorithm.max_iterations);
  EXPECT_EQ(params["algorithm"]["restarts"], defaults.algorithm.restarts);
  EXPECT_EQ(params["algorithm"]["seed"], defaults.algorithm.seed);
  EXPECT_DOUBLE_EQ(params["algorithm"]["horizon"], defaults.algorithm.horizon);

  // A partial group keeps the defaults of the fields it leaves out.
  document["params"] = {{"adaptation", {{"kappa", 0.5}}}};
  const Scenario partial = ScenarioFromJson(document);
  EXPECT_DOUBLE_EQ(partial.params.adaptation.kappa, 0.5);
  EXPECT_DOUBLE_EQ(partial.params.adaptation.mu, defaults.adaptation.mu);
}

// ---- The parameter table: one row per field drives the decoder, the encoder, Validate's
// ranges, the OpenAPI schema and the studio's panel. Every check below walks the table.

// A value of `field`'s kind, as the format writes it.
json Written(const ParamField& field, double number) {
  if (field.integer()) return static_cast<std::int64_t>(number);
  return number;
}

// Values next to the field's range, one per finite bound: `outside`, the bound itself when it
// is exclusive and the next representable value beyond it when inclusive; inside, the reverse.
std::vector<json> NextToTheRange(const ParamField& field, bool outside) {
  std::vector<json> values;
  if (outside && !field.choices.empty()) values.push_back("no-such-choice");
  if (!outside) {
    for (const auto& choice : field.choices) values.push_back(std::string(choice));
  }
  const auto next = [&field](double value, double direction) {
    return field.integer() ? value + direction : std::nextafter(value, direction * kNoParamBound);
  };
  for (const auto& [bound, away] : {std::pair{field.lower, -1.0}, std::pair{field.upper, 1.0}}) {
    if (!std::isfinite(bound.value)) continue;
    const bool step = outside == bound.inclusive;
    const double value = step ? next(bound.value, outside ? away : -away) : bound.value;
    values.push_back(Written(field, value));
  }
  return values;
}

// The problems of the base scenario with `field` set to `value` in the document.
std::vector<FieldError> ErrorsWith(const ParamField& field, const json& value) {
  json document = BaseScenario();
  document[json::json_pointer(field.pointer())] = value;
  return DecodeErrors(document);
}

TEST(ParamTable, EveryFieldHasAPointerAGroupAndABound) {
  for (const auto& field : ParamTable()) {
    SCOPED_TRACE(field.pointer());
    EXPECT_EQ(&FindParam(field.pointer()), &field);
    EXPECT_FALSE(field.help.empty());
    EXPECT_FALSE(field.label.empty());
    const bool bounded = std::isfinite(field.lower.value) || std::isfinite(field.upper.value);
    EXPECT_TRUE(bounded || !field.choices.empty()) << "no range and no choices";
    EXPECT_FALSE(RangeRule(field).empty());
  }
}

// The ranges, written out once more as the format's contract (MATH.md, README): every other
// test here takes them from the table, so only this one fails when a range moves.
TEST(ParamTable, TheRangesAreTheFormatsContract) {
  const std::vector<std::pair<std::string, std::string>> kRules = {
      {"/params/verify/clearance", "must not be negative"},
      {"/params/robot/radius", "must not be negative"},
      {"/params/funnel/rho0",
       "must be in (0, 1]: with ρ0 = 1 the funnel starts as the whole state space"},
      {"/params/funnel/rho_inf", "must be in (0, 1)"},
      {"/params/funnel/decay",
       "must be positive: with l = 0 the funnel never closes onto the target"},
      {"/params/controller/gain", "must be positive"},
      {"/params/controller/input_limit", "must not be negative (0: no limit)"},
      {"/params/circumvent/smoothness", "must be positive"},
      {"/params/circumvent/margin_height", "must not be negative"},
      {"/params/circumvent/margin_time", "must be positive (δt ∈ R+)"},
      {"/params/circumvent/early_window", "must be one of: clip, paper"},
      {"/params/adaptation/mu", "must be positive"},
      {"/params/adaptation/kappa", "must be positive"},
      {"/params/adaptation/theta0", "must be positive"},
      {"/params/adaptation/sign_sharpness", "must be positive"},
      {"/params/smooth_max/nu", "must be positive"},
      {"/params/algorithm/strategy", "must be one of: paper, projection, search, guided"},
      // 0: the plain funnel controller, no circumvent (the engine's tests use it).
      {"/params/algorithm/max_iterations", "must not be negative"},
      {"/params/algorithm/restarts", "must not be negative"},
      {"/params/algorithm/seed", "must not be negative"},
      {"/params/algorithm/horizon", "must be positive"},
  };
  ASSERT_EQ(kRules.size(), ParamTable().size());
  for (std::size_t k = 0; k < kRules.size(); ++k) {
    EXPECT_EQ(ParamTable()[k].pointer(), kRules[k].first);
    EXPECT_EQ(RangeRule(ParamTable()[k]), kRules[k].second) << kRules[k].first;
  }
}

TEST(ParamTable, TheDecoderRejectsAValueJustOutsideTheRangeNamingTheField) {
  for (const auto& field : ParamTable()) {
    for (const json& value : NextToTheRange(field, true)) {
      SCOPED_TRACE(field.pointer() + " = " + value.dump());
      const auto errors = ErrorsWith(field, value);
      const FieldError* error = FindPointer(errors, field.pointer());
      ASSERT_NE(error, nullptr) << Listing(errors);
      if (field.choices.empty() && !field.integer()) {
        // Validate's message: the table's rule and the value.
        EXPECT_EQ(error->message.rfind(RangeRule(field) + " (got ", 0), 0u) << error->message;
      }
    }
  }
}

TEST(ParamTable, TheDecoderAcceptsEveryValueJustInsideTheRange) {
  for (const auto& field : ParamTable()) {
    for (const json& value : NextToTheRange(field, false)) {
      SCOPED_TRACE(field.pointer() + " = " + value.dump());
      // The arena's bounds may still object (ρ0 tiny leaves no room for ρ∞; ρ∞ near 1 is
      // beyond this target's bound), with a fix below the bound, but no range check of the field.
      for (const auto& error : ErrorsWith(field, value)) {
        if (error.pointer != field.pointer()) continue;
        const bool arena_bound = error.fix.has_value() &&
                                 error.message.find("cannot work here") != std::string::npos;
        EXPECT_TRUE(arena_bound) << error.message;
      }
    }
  }
}

TEST(ParamTable, ValidateChecksEveryRangeOfAScenarioBuiltInCode) {
  for (const auto& field : ParamTable()) {
    for (const json& value : NextToTheRange(field, true)) {
      if (!field.choices.empty() || !value.is_number()) continue;
      SCOPED_TRACE(field.pointer() + " = " + value.dump());
      Scenario scenario = ScenarioFromJson(BaseScenario());
      const ParamValue current = field.get(scenario.params);
      if (std::holds_alternative<int>(current)) {
        field.set(scenario.params, value.get<int>());
      } else if (std::holds_alternative<std::uint64_t>(current)) {
        continue;  // its only bound is 0, below which no uint64 goes
      } else if (std::holds_alternative<std::optional<double>>(current)) {
        field.set(scenario.params, std::optional<double>(value.get<double>()));
      } else {
        field.set(scenario.params, value.get<double>());
      }
      const auto errors = Validate(scenario);
      EXPECT_NE(FindPointer(errors, field.pointer()), nullptr) << Listing(errors);
    }
  }
}

TEST(ParamTable, EveryDefaultRoundTrips) {
  const Scenario decoded = ScenarioFromJson(BaseScenario());
  const json written = ScenarioToJson(decoded);
  for (const auto& field : ParamTable()) {
    SCOPED_TRACE(field.pointer());
    const ParamValue default_value = field.default_value();
    EXPECT_EQ(field.get(decoded.params), default_value);
    const json::json_pointer at(field.pointer());
    if (field.omit_default || std::holds_alternative<std::optional<double>>(default_value)) {
      EXPECT_FALSE(written.contains(at)) << "written at its default: " << written[at];
    } else {
      ASSERT_TRUE(written.contains(at));
    }
    // Given explicitly, the default decodes to itself and is written as when left out.
    json document = BaseScenario();
    if (written.contains(at)) {
      document[at] = written[at];
      const Scenario explicit_default = ScenarioFromJson(document);
      EXPECT_EQ(field.get(explicit_default.params), default_value);
      EXPECT_EQ(ScenarioToJson(explicit_default), written);
    }
  }
}

TEST(ParamTable, TheServedTableAndTheSchemasAgreeWithIt) {
  const json served = ParamTableToJson();
  const json schema = ParamsSchema();
  const json openapi = BuildOpenApi(ServerLimits{})["components"]["schemas"]["Params"];
  const json written = ScenarioToJson(ScenarioFromJson(BaseScenario()));
  std::size_t rows = 0;
  ASSERT_EQ(served["groups"].size(), ParamGroups().size());
  for (std::size_t g = 0; g < ParamGroups().size(); ++g) {
    const json& group = served["groups"][g];
    EXPECT_EQ(group["name"], std::string(ParamGroups()[g].name));
    EXPECT_EQ(group["title"], std::string(ParamGroups()[g].title));
    for (const json& row : group["fields"]) {
      ++rows;
      const ParamField& field = FindParam(row["pointer"].get<std::string>());
      SCOPED_TRACE(field.pointer());
      EXPECT_EQ(row["name"], std::string(field.name));
      EXPECT_EQ(row["rule"], RangeRule(field));
      const char* kind = !field.choices.empty() ? "choice" : field.integer() ? "integer" : "real";
      EXPECT_EQ(row["kind"], kind);
      const json& own = row["schema"];
      EXPECT_EQ(schema["properties"][group["name"].get<std::string>()]["properties"]
                      [row["name"].get<std::string>()],
                own);
      const json& published = openapi["properties"][group["name"].get<std::string>()]["properties"]
                                     [row["name"].get<std::string>()];
      // The OpenAPI document adds the server's own maxima (--max-horizon, …), nothing else.
      for (const auto& [key, value] : own.items()) EXPECT_EQ(published[key], value) << key;
      const auto bound = [&own](const char* inclusive, const char* exclusive) -> ParamBound {
        if (own.contains(inclusive)) return {own[inclusive].get<double>(), true};
        if (own.contains(exclusive)) return {own[exclusive].get<double>(), false};
        return {kNoParamBound, false};
      };
      if (field.choices.empty()) {
        EXPECT_EQ(own["type"], field.integer() ? "integer" : "number");
        const ParamBound lower = bound("minimum", "exclusiveMinimum");
        const ParamBound upper = bound("maximum", "exclusiveMaximum");
        EXPECT_EQ(std::isfinite(lower.value), std::isfinite(field.lower.value));
        if (std::isfinite(field.lower.value)) {
          EXPECT_EQ(lower.value, field.lower.value);
          EXPECT_EQ(lower.inclusive, field.lower.inclusive);
        }
        EXPECT_EQ(std::isfinite(upper.value), std::isfinite(field.upper.value));
        if (std::isfinite(field.upper.value)) {
          EXPECT_EQ(upper.value, field.upper.value);
          EXPECT_EQ(upper.inclusive, field.upper.inclusive);
        }
      } else {
        ASSERT_EQ(own["enum"].size(), field.choices.size());
      }
      const ParamValue default_value = field.default_value();
      if (std::holds_alternative<std::optional<double>>(default_value)) {
        EXPECT_TRUE(row["default"].is_null());
        EXPECT_FALSE(own.contains("default"));
      } else {
        if (!field.omit_default) {
          EXPECT_EQ(row["default"], written[json::json_pointer(field.pointer())]);
        }
        EXPECT_EQ(own["default"], row["default"]);
      }
    }
  }
  EXPECT_EQ(rows, ParamTable().size());
}

// The studio's slider comes from the table too: it must never offer a value Validate refuses
// (params.js once let margin_time reach 0 where δt ∈ R+ is required), and must show the default.
TEST(ParamTable, EverySliderLiesInsideTheValidRangeAndShowsTheDefault) {
  for (const auto& field : ParamTable()) {
    if (!field.choices.empty()) continue;
    SCOPED_TRACE(field.pointer());
    const ParamSlider& slider = field.slider;
    EXPECT_LT(slider.min, slider.max);
    EXPECT_GT(slider.step, 0.0);
    if (slider.log) {
      EXPECT_GT(slider.min, 0.0);
    }
    const auto value_at = [&field](double x) {
      return field.integer() ? ParamValue(static_cast<int>(x)) : ParamValue(x);
    };
    for (double end : {slider.min, slider.max}) {
      const auto problem = RangeProblem(field, value_at(end));
      EXPECT_FALSE(problem.has_value()) << "the slider reaches " << end << ": " << *problem;
    }
    const ParamValue default_value = field.default_value();
    if (const auto* real = std::get_if<double>(&default_value)) {
      EXPECT_GE(*real, slider.min);
      EXPECT_LE(*real, slider.max);
    }
  }
  EXPECT_GT(FindParam("/params/circumvent/margin_time").slider.min, 0.0);
}

TEST(Codec, ModelParametersDefaultFromTheCatalogue) {
  json document = BaseScenario();
  document["model"] = {{"kind", "omnidirectional_current"}, {"shear", 0.05}};
  const Scenario scenario = ScenarioFromJson(document);
  const json model = ScenarioToJson(scenario)["model"];
  for (const auto& info : ModelCatalog()) {
    if (info.kind != "omnidirectional_current") continue;
    ASSERT_FALSE(info.parameters.empty());
    for (const auto& parameter : info.parameters) {
      ASSERT_TRUE(model.contains(parameter.name)) << parameter.name;
      const double expected = parameter.name == "shear" ? 0.05 : parameter.default_value;
      EXPECT_DOUBLE_EQ(model[parameter.name].get<double>(), expected) << parameter.name;
    }
  }
}

// Decoding what was encoded gives the same document, for every shape and model kind.
void ExpectRoundTrip(const json& document) {
  const json first = ScenarioToJson(ScenarioFromJson(document));
  const json second = ScenarioToJson(ScenarioFromJson(first));
  EXPECT_EQ(first, second) << first.dump(2) << "\n---\n" << second.dump(2);
}

TEST(Codec, RoundTripOfEveryShapeAndModel) {
  json document = BaseScenario();
  document["target"]["eta"] = {4.25, 3.74};
  document["obstacles"].push_back(
      {{"id", "tri"}, {"shape", "polygon"}, {"vertices", {{3.5, 1.0}, {4.0, 1.0}, {3.7, 1.5}}}});
  document["params"] = {{"algorithm", {{"seed", 42}, {"restarts", 0}}},
                        {"funnel", {{"decay", 0.9}}}};
  ExpectRoundTrip(document);
  const Scenario scenario = ScenarioFromJson(document);
  ASSERT_TRUE(scenario.target.eta.has_value());
  EXPECT_DOUBLE_EQ((*scenario.target.eta)[1], 3.74);
  EXPECT_EQ(scenario.params.algorithm.seed, 42u);
  EXPECT_EQ(scenario.obstacles.size(), 3u);
  EXPECT_EQ(scenario.obstacles[2].shape->kind(), ShapeKind::kPolygon);

  document["model"] = {{"kind", "omnidirectional_current"}, {"swirl", 0.0}};
  ExpectRoundTrip(document);
  ExpectRoundTrip(Base3d());
  EXPECT_EQ(ScenarioToJson(ScenarioFromJson(Base3d()))["model"]["dimension"], 3);
}

TEST(Codec, RoundTripOfEveryExample) {
  int checked = 0;
  for (const char* name : {"paper-fig", "task1", "task2", "task3"}) {
    std::ifstream in(std::string(FUNNELRAS_EXAMPLES_DIR) + "/" + name + ".json");
    ASSERT_TRUE(in) << name;
    std::stringstream text;
    text << in.rdbuf();
    const json original = ParseJson(text.str());
    const Scenario scenario = ScenarioFromJson(original);
    const json encoded = ScenarioToJson(scenario);
    // The examples write every field out, so encoding gives the very same document back.
    EXPECT_EQ(encoded, original) << name << "\n" << json::diff(original, encoded).dump(2);
    ExpectRoundTrip(original);
    ++checked;
  }
  EXPECT_EQ(checked, 4);
}

// ---- ParseJson ----

std::vector<FieldError> ParseErrors(const std::string& text) {
  try {
    ParseJson(text);
  } catch (const ScenarioError& e) {
    return e.errors();
  }
  return {};
}

TEST(ParseJson, AcceptsValidText) {
  const json parsed = ParseJson(R"({"a": [1, {"b": 2}], "c": {"a": 3}})");
  EXPECT_EQ(parsed["a"][1]["b"], 2);
}

TEST(ParseJson, SyntaxErrorNamesTheBytePosition) {
  const auto errors = ParseErrors(R"({"a": 1,, "b": 2})");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].pointer, "");
  EXPECT_NE(errors[0].message.find("byte 9"), std::string::npos) << errors[0].message;
  EXPECT_EQ(errors[0].message.find("json.exception"), std::string::npos) << errors[0].message;
}

TEST(ParseJson, RejectsTrailingGarbageAndEmptyText) {
  EXPECT_EQ(ParseErrors(R"({"a": 1} x)").size(), 1u);
  EXPECT_EQ(ParseErrors("").size(), 1u);
  EXPECT_EQ(ParseErrors("[1, 2").size(), 1u);
}

TEST(ParseJson, RejectsNumberOverflowNamingTheField) {
  const auto errors = ParseErrors(R"({"radius": 1e400})");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].pointer, "/radius");
  EXPECT_NE(errors[0].message.find("1e400"), std::string::npos) << errors[0].message;
  const auto in_array = ParseErrors(R"({"a": {"b": [1, 2, -1e400]}})");
  ASSERT_EQ(in_array.size(), 1u);
  EXPECT_EQ(in_array[0].pointer, "/a/b/2");
  EXPECT_EQ(ParseErrors("1e400").at(0).pointer, "");
}

TEST(ParseJson, RejectsDuplicateKeysWithTheirPointer) {
  const auto errors =
      ParseErrors(R"({"params": {"funnel": {"rho0": 1, "decay": 0.7, "rho0": 2}}})");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].pointer, "/params/funnel/rho0");
  EXPECT_NE(errors[0].message.find("duplicate"), std::string::npos);

  const auto in_array = ParseErrors(R"({"obstacles": [{"id": "a"}, {"id": "b", "id": "c"}]})");
  ASSERT_EQ(in_array.size(), 1u);
  EXPECT_EQ(in_array[0].pointer, "/obstacles/1/id");

  // The same key in sibling objects is fine.
  EXPECT_TRUE(ParseErrors(R"({"a": {"x": 1}, "b": {"x": 2}, "c": [{"x": 3}, {"x": 4}]})").empty());
}

TEST(ParseJson, RejectsDeepNesting) {
  const std::string deep_arrays = std::string(100, '[') + std::string(100, ']');
  auto errors = ParseErrors(deep_arrays);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].message.find("64"), std::string::npos) << errors[0].message;

  std::string deep_objects;
  for (int k = 0; k < 100; ++k) deep_objects += R"({"a":)";
  deep_objects += "1" + std::string(100, '}');
  errors = ParseErrors(deep_objects);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].pointer.rfind("/a/a/", 0), 0u) << errors[0].pointer;

  // 64 levels are still accepted.
  EXPECT_TRUE(ParseErrors(std::string(64, '[') + std::string(64, ']')).empty());
  EXPECT_EQ(ParseErrors(std::string(65, '[') + std::string(65, ']')).size(), 1u);
}

TEST(ParseJson, DepthLimitIsSixtyFourLevelsOfAnyKind) {
  // 64 levels, objects and arrays alternating: {"a":[{"a":[…]}]}.
  auto nested = [](int levels) {
    std::string open, close;
    for (int level = 0; level < levels; ++level) {
      open += level % 2 == 0 ? R"({"a":)" : "[";
      close = (level % 2 == 0 ? "}" : "]") + close;
    }
    return open + "1" + close;
  };
  const json accepted = ParseJson(nested(64));
  EXPECT_EQ(accepted.at(json::json_pointer("/a/0/a/0/a")).size(), 1u);

  // The 65th level is refused with the pointer of the value that opens it: /a/0 repeated 32
  // times, the array of the 64th level holding it at index 0.
  const auto errors = ParseErrors(nested(65));
  ASSERT_EQ(errors.size(), 1u);
  std::string expected;
  for (int pair = 0; pair < 32; ++pair) expected += "/a/0";
  EXPECT_EQ(errors[0].pointer, expected);
  EXPECT_EQ(errors[0].message, "nesting deeper than 64 levels is not accepted");
}

TEST(ParseJson, DuplicateKeyInANestedArrayElement) {
  const auto errors = ParseErrors(R"({"a": [{}, [], 7, {"b": 1, "c": {"b": 2}, "b": 3}]})");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].pointer, "/a/3/b");
  EXPECT_EQ(errors[0].message, R"(duplicate key "b")");
  // The pointer escapes the key (RFC 6901).
  EXPECT_EQ(ParseErrors(R"({"x": [{"a/b~": 1, "a/b~": 2}]})").at(0).pointer, "/x/0/a~1b~0");
}

// Bodies of about 1 MB made of many small containers: every one is kept (the parser stays
// linear in their number; codec_bench times it).
TEST(ParseJson, KeepsEightyFiveThousandSiblingContainers) {
  constexpr int kCount = 85000;
  std::string objects = R"({"name": "x", "extra": {)";
  for (int k = 0; k < kCount; ++k) {
    objects += (k > 0 ? ",\"k" : "\"k") + std::to_string(k) + "\":{}";
  }
  objects += "}}";
  EXPECT_GT(objects.size(), 1000000u);
  const json parsed_objects = ParseJson(objects);
  ASSERT_EQ(parsed_objects.at("extra").size(), static_cast<std::size_t>(kCount));
  EXPECT_EQ(parsed_objects.at("extra").at("k84999"), json::object());
  EXPECT_EQ(parsed_objects.at("name"), "x");

  std::string arrays = "[";
  for (int k = 0; k < kCount; ++k) arrays += k > 0 ? ",[]" : "[]";
  arrays += ",[1]]";
  const json parsed_arrays = ParseJson(arrays);
  ASSERT_EQ(parsed_arrays.size(), static_cast<std::size_t>(kCount) + 1);
  EXPECT_EQ(parsed_arrays.at(kCount - 1), json::array());
  EXPECT_EQ(parsed_arrays.at(kCount), json::array({1}));
}

TEST(ParseJson, DuplicateKeyInAScenarioFile) {
  std::ifstream in(std::string(FUNNELRAS_EXAMPLES_DIR) + "/task1.json");
  ASSERT_TRUE(in);
  std::stringstream text;
  text << in.rdbuf();
  std::string body = text.str();
  const auto at = body.find("\"mu\"");
  ASSERT_NE(at, std::string::npos);
  body.insert(at, "\"mu\": 0.2, ");
  const auto errors = ParseErrors(body);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].pointer, "/params/adaptation/mu");
}

// ---- ResultToJson ----

// A run with `n` samples over [0, 10] s whose input spikes at sample `spike`.
RunResult FakeRun(std::size_t n, std::size_t spike) {
  RunResult run;
  run.start = Vector::Zero(3);
  run.status = RunStatus::kSuccess;
  run.iterations = 1;
  run.attempts = 1;
  Trajectory& tr = run.trajectory;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = 10.0 * static_cast<double>(k) / static_cast<double>(n - 1);
    tr.t.push_back(t);
    tr.x.push_back(Vector::Constant(3, t));
    tr.xdot.push_back(Vector::Zero(3));
    Vector u = Vector::Constant(3, std::sin(t));
    if (k == spike) u[1] = -812.0;
    tr.u.push_back(u);
    tr.alpha.push_back(Vector::Zero(1));
    tr.lower.push_back(Vector::Constant(2, -t));
    tr.upper.push_back(Vector::Constant(2, t + 1.0));
  }
  Circumvent c;
  c.obstacle = 0;
  c.obstacle_id = "block";
  c.dim = 1;
  c.side = Side::kLower;
  c.t_enter = 1.0;
  c.t_exit = 2.0;
  c.center = 1.5;
  c.radius = 0.6;
  c.height = 3.5;
  c.smoothness = 0.001;
  run.circumvents.push_back(c);
  run.metrics.reach_time = 6.4;
  run.metrics.min_clearance = 0.021;
  run.metrics.max_abs_input = 812.0;
  run.metrics.control_effort = 95.0;
  run.metrics.min_funnel_margin = 0.01;
  IterationRecord first;
  first.iteration = 0;
  first.hit = Hit{0, "block", 1.0, 2.0};
  first.choice = Choice{1, Side::kLower, "obstacle touches the lower face"};
  first.outcome = "hit block";
  first.trajectory = tr;
  IterationRecord last;
  last.iteration = 1;
  last.outcome = "success";
  run.log = {first, last};
  return run;
}

Scenario Task1() { return ScenarioFromJson(BaseScenario()); }

// The format has no "stopped" status: a stopped run is written as it always was, failed and
// marked stopped; a failed one is not marked.
// Two runs, the first cut short by the deadline.
SynthesisResult FirstRunStopped() {
  SynthesisResult result;
  result.runs.push_back(FakeRun(50, 10));
  result.runs.push_back(FakeRun(50, 10));
  result.runs[0].status = RunStatus::kStopped;
  result.runs[0].reason = "stopped before a controller was found";
  result.stopped = true;
  return result;
}

TEST(ResultToJson, AStoppedRunIsWrittenFailedAndMarkedStopped) {
  SynthesisResult result = FirstRunStopped();
  result.runs[1].status = RunStatus::kFailed;
  result.runs[1].reason = "no controller found";
  const json out = ResultToJson(Task1(), result);
  EXPECT_EQ(out["stopped"], true);
  EXPECT_EQ(out["runs"][0]["status"], "failed");
  EXPECT_EQ(out["runs"][0]["stopped"], true);
  EXPECT_EQ(out["runs"][1]["status"], "failed");
  EXPECT_EQ(out["runs"][1]["stopped"], false);
}

// A start never begun (the deadline passed during an earlier one) says so: "not_attempted",
// marked stopped, in both encoders, and it reads back as such with nothing to draw.
TEST(ResultToJson, ARunNeverAttemptedIsWrittenAndReadAsSuch) {
  SynthesisResult result = FirstRunStopped();
  result.runs[1] = RunResult{};
  result.runs[1].start = result.runs[0].start;
  result.runs[1].status = RunStatus::kNotAttempted;
  result.runs[1].reason = "not attempted: the deadline had passed before this start's turn";
  const json tree = ResultToJson(Task1(), result);
  const json text = json::parse(WriteResultJson(Task1(), result));
  for (const json& out : {tree, text}) {
    EXPECT_EQ(out["runs"][0]["status"], "failed");
    EXPECT_EQ(out["runs"][1]["status"], "not_attempted");
    EXPECT_EQ(out["runs"][1]["stopped"], true);
    EXPECT_EQ(out["runs"][1]["attempts"], 0);
  }
  const SynthesisResult back = ResultFromJson(tree, Task1());
  ASSERT_EQ(back.runs.size(), 2u);
  EXPECT_EQ(back.runs[1].status, RunStatus::kNotAttempted);
  EXPECT_TRUE(back.runs[1].trajectory.empty());
  json unknown = tree;
  unknown["runs"][1]["status"] = "skipped";
  try {
    ResultFromJson(unknown, Task1());
    ADD_FAILURE() << "an unknown status was read";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("not_attempted"), std::string::npos) << e.what();
  }
}

TEST(ResultToJson, EncodesTheResultFormat) {
  SynthesisResult result;
  result.runs.push_back(FakeRun(50, 10));
  result.warnings.push_back("a warning");
  result.total_ms = 1.25;
  const json out = ResultToJson(Task1(), result);
  EXPECT_EQ(out["format"], "funnel-ras-result/1");
  EXPECT_EQ(out["name"], "base");
  EXPECT_EQ(out["warnings"], json::array({"a warning"}));
  EXPECT_DOUBLE_EQ(out["timing"]["total_ms"].get<double>(), 1.25);
  EXPECT_EQ(out["stopped"], false);
  const json& run = out["runs"][0];
  EXPECT_EQ(run["status"], "success");
  EXPECT_TRUE(run["reason"].is_null());
  EXPECT_FALSE(run.contains("pointer"));
  EXPECT_EQ(run["iterations"], 1);
  EXPECT_EQ(run["attempts"], 1);
  EXPECT_EQ(run["end"], ToString(SimulationStatus::kHorizon));
  const json& c = run["circumvents"][0];
  EXPECT_EQ(c["obstacle"], "block");
  EXPECT_EQ(c["obstacle_index"], 0);
  EXPECT_EQ(c["dim"], 1);
  EXPECT_EQ(c["side"], "lower");
  for (const char* key :
       {"t_enter", "t_exit", "center", "radius", "height", "base", "smoothness"}) {
    EXPECT_TRUE(c[key].is_number()) << key;
  }
  EXPECT_EQ(run["trajectory"]["t"].size(), 50u);
  EXPECT_EQ(run["trajectory"]["x"][3].size(), 3u);
  EXPECT_EQ(run["funnel"]["t"], run["trajectory"]["t"]);
  EXPECT_EQ(run["funnel"]["lower"][3].size(), 2u);
  EXPECT_DOUBLE_EQ(run["metrics"]["reach_time"].get<double>(), 6.4);
  EXPECT_DOUBLE_EQ(run["metrics"]["min_clearance"].get<double>(), 0.021);
  const json& log = run["log"];
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[0]["hit"]["obstacle"], "block");
  EXPECT_EQ(log[0]["choice"]["side"], "lower");
  EXPECT_EQ(log[0]["choice"]["why"], "obstacle touches the lower face");
  EXPECT_TRUE(log[1]["hit"].is_null());
  EXPECT_TRUE(log[1]["choice"].is_null());
  EXPECT_EQ(log[1]["outcome"], "success");
  EXPECT_FALSE(log[0].contains("trajectory"));

  ResultJsonOptions options;
  options.include_iteration_trajectories = true;
  const json with = ResultToJson(Task1(), result, options);
  EXPECT_EQ(with["runs"][0]["log"][0]["trajectory"]["t"].size(), 50u);
  EXPECT_FALSE(with["runs"][0]["log"][1].contains("trajectory"));
}

TEST(ResultToJson, ThinningKeepsTheInputPeak) {
  const std::size_t n = 10001;
  const std::size_t spike = 5003;
  SynthesisResult result;
  result.runs.push_back(FakeRun(n, spike));
  ResultJsonOptions options;
  options.max_samples = 100;
  const json run = ResultToJson(Task1(), result, options)["runs"][0];
  const json& t = run["trajectory"]["t"];
  ASSERT_LE(t.size(), 100u);
  ASSERT_GE(t.size(), 50u);
  EXPECT_DOUBLE_EQ(t.front().get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(t.back().get<double>(), 10.0);
  for (std::size_t k = 1; k < t.size(); ++k) EXPECT_LT(t[k - 1], t[k]);
  for (const char* key : {"x", "u"}) EXPECT_EQ(run["trajectory"][key].size(), t.size());
  EXPECT_EQ(run["funnel"]["t"], t);
  EXPECT_EQ(run["funnel"]["lower"].size(), t.size());
  EXPECT_EQ(run["funnel"]["upper"].size(), t.size());

  const double spike_time = result.runs[0].trajectory.t[spike];
  bool found = false;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k].get<double>() == spike_time) {
      found = true;
      EXPECT_DOUBLE_EQ(run["trajectory"]["u"][k][1].get<double>(), -812.0);
      // The selection is one: x and the funnel belong to the same sample.
      EXPECT_DOUBLE_EQ(run["trajectory"]["x"][k][0].get<double>(), spike_time);
      EXPECT_DOUBLE_EQ(run["funnel"]["upper"][k][0].get<double>(), spike_time + 1.0);
    }
  }
  EXPECT_TRUE(found) << "the sample with the largest |u| was thinned away";
}

// The numbers a result document's runs write: per kept sample its state, input and bounds.
std::size_t ResponseNumbers(const json& doc) {
  std::size_t numbers = 0;
  for (const auto& run : doc["runs"]) {
    for (std::size_t k = 0; k < run["trajectory"]["t"].size(); ++k) {
      numbers += run["trajectory"]["x"][k].size() + run["trajectory"]["u"][k].size() +
                 run["funnel"]["lower"][k].size() + run["funnel"]["upper"][k].size();
    }
  }
  return numbers;
}

// A cap the answer is over thins every run to the largest common count that fits, keeps each
// run's ends, states the larger deviation, and names the cap; one it is within changes nothing.
TEST(ResultToJson, TheResponseCapThinsToTheLargestCountThatFitsAndSaysSo) {
  const Scenario fig = funnelras::testing::PaperFig();
  const SynthesisResult result = Synthesize(fig);
  const json full = ResultToJson(fig, result);
  const std::size_t numbers = ResponseNumbers(full);
  ASSERT_GT(numbers, 20000u);
  ResultJsonOptions options;
  options.max_numbers = numbers;
  options.max_numbers_source = "--cap-flag";
  EXPECT_EQ(ResultToJson(fig, result, options), full);

  options.max_numbers = 10000;
  const json capped = ResultToJson(fig, result, options);
  ASSERT_TRUE(capped.contains("thinned"));
  const std::size_t n = capped["thinned"]["max_samples"].get<std::size_t>();
  EXPECT_EQ(capped["thinned"]["max_numbers"], 10000);
  const std::string reason = capped["thinned"]["reason"].get<std::string>();
  EXPECT_NE(reason.find("at most 10000 numbers (--cap-flag)"), std::string::npos) << reason;
  EXPECT_NE(reason.find(std::to_string(numbers)), std::string::npos) << reason;
  EXPECT_NE(capped["warnings"].back().get<std::string>().find("--cap-flag"), std::string::npos);
  EXPECT_LE(ResponseNumbers(capped), 10000u);
  std::size_t one_more = 0;  // n + 1 samples a run would not fit
  for (std::size_t r = 0; r < full["runs"].size(); ++r) {
    const json& run = capped["runs"][r];
    const json& whole = full["runs"][r];
    const std::size_t kept = run["trajectory"]["t"].size();
    EXPECT_LE(kept, n);
    EXPECT_EQ(run["funnel"]["upper"].size(), kept);
    EXPECT_EQ(run["trajectory"]["t"].front(), whole["trajectory"]["t"].front());
    EXPECT_EQ(run["trajectory"]["t"].back(), whole["trajectory"]["t"].back());
    EXPECT_GT(run["trajectory"]["tolerance"].get<double>(),
              whole["trajectory"]["tolerance"].get<double>());
    const std::size_t per_sample = whole["trajectory"]["x"][0].size() +
                                   whole["trajectory"]["u"][0].size() +
                                   2 * whole["funnel"]["lower"][0].size();
    one_more += std::min(whole["trajectory"]["t"].size(), n + 1) * per_sample;
  }
  EXPECT_GT(one_more, 10000u);
}

TEST(ResultToJson, ShortTrajectoriesAreNotThinned) {
  SynthesisResult result;
  result.runs.push_back(FakeRun(2000, 7));
  const json run = ResultToJson(Task1(), result)["runs"][0];
  EXPECT_EQ(run["trajectory"]["t"].size(), 2000u);
}

TEST(ResultToJson, RejectedRunWithEmptyTrajectory) {
  RunResult run;
  run.start = Vector::Constant(3, 2.5);
  run.status = RunStatus::kRejected;
  run.reason = "the start lies inside obstacle \"block\"";
  run.pointer = "/starts/0";
  SynthesisResult result;
  result.runs.push_back(run);
  const json out = ResultToJson(Task1(), result)["runs"][0];
  EXPECT_EQ(out["status"], "rejected");
  EXPECT_EQ(out["pointer"], "/starts/0");
  EXPECT_EQ(out["reason"], run.reason);
  EXPECT_TRUE(out["trajectory"]["t"].empty());
  EXPECT_TRUE(out["trajectory"]["x"].is_array());
  EXPECT_TRUE(out["funnel"]["lower"].empty());
  EXPECT_TRUE(out["metrics"]["reach_time"].is_null());
  EXPECT_TRUE(out["metrics"]["min_clearance"].is_null());
  EXPECT_TRUE(out["log"].empty());
}

TEST(ResultToJson, NeverWritesNonFiniteNumbers) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::function<void(RunResult&)>> poisons = {
      [&](RunResult& r) { r.metrics.max_abs_input = inf; },
      [&](RunResult& r) { r.metrics.min_clearance = nan; },
      [&](RunResult& r) { r.metrics.control_effort = nan; },
      [&](RunResult& r) { r.trajectory.x[3][1] = nan; },
      [&](RunResult& r) { r.trajectory.u[0][0] = -inf; },
      [&](RunResult& r) { r.trajectory.upper[5][0] = inf; },
      [&](RunResult& r) { r.circumvents[0].height = nan; },
      [&](RunResult& r) { r.log[0].hit->t_exit = inf; },
      [&](RunResult& r) { r.start[0] = nan; },
  };
  for (std::size_t k = 0; k < poisons.size(); ++k) {
    SynthesisResult result;
    result.runs.push_back(FakeRun(20, 3));
    poisons[k](result.runs[0]);
    EXPECT_THROW(ResultToJson(Task1(), result), std::logic_error) << "poison " << k;
  }
  // reach_time is optional: a non-finite one is written as null.
  SynthesisResult result;
  result.runs.push_back(FakeRun(20, 3));
  result.runs[0].metrics.reach_time = inf;
  EXPECT_TRUE(ResultToJson(Task1(), result)["runs"][0]["metrics"]["reach_time"].is_null());
  // So is the clearance's tolerance when the path cannot be bounded (ComputeMetrics makes it ∞).
  result.runs[0].metrics.clearance_tolerance = inf;
  EXPECT_TRUE(
      ResultToJson(Task1(), result)["runs"][0]["metrics"]["clearance_tolerance"].is_null());
}

TEST(ResultToJson, MismatchedSampleCountsAreABug) {
  SynthesisResult result;
  result.runs.push_back(FakeRun(20, 3));
  result.runs[0].trajectory.u.pop_back();
  EXPECT_THROW(ResultToJson(Task1(), result), std::logic_error);
}

// ---- ModelsToJson, ErrorsToJson ----

TEST(ModelsToJson, ListsTheCatalogue) {
  const json models = ModelsToJson()["models"];
  ASSERT_EQ(models.size(), ModelCatalog().size());
  bool saw_omni = false;
  bool saw_integrator = false;
  for (const auto& model : models) {
    for (const char* key : {"kind", "description", "state_size", "constrained", "parameters",
                            "state_names", "input_names"}) {
      EXPECT_TRUE(model.contains(key)) << model["kind"] << " " << key;
    }
    if (model["kind"] == "omnidirectional") {
      saw_omni = true;
      EXPECT_EQ(model["state_size"], 3);
      EXPECT_EQ(model["constrained"], json::array({0, 1}));
      EXPECT_EQ(model["input_names"].size(), 3u);
    }
    if (model["kind"] == "single_integrator") {
      saw_integrator = true;
      EXPECT_TRUE(model["state_size"].is_null());
      EXPECT_EQ(model["dimension"]["minimum"], 1);
      EXPECT_EQ(model["dimension"]["maximum"], 64);
    }
    for (const auto& parameter : model["parameters"]) {
      EXPECT_TRUE(parameter["name"].is_string());
      EXPECT_TRUE(parameter["default"].is_number());
      EXPECT_TRUE(parameter["description"].is_string());
    }
  }
  EXPECT_TRUE(saw_omni);
  EXPECT_TRUE(saw_integrator);
}

TEST(ErrorsToJson, ListsPointerAndMessage) {
  const json out = ErrorsToJson({{"/obstacles/2/radius", "must be positive"}, {"", "bad"}});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0]["pointer"], "/obstacles/2/radius");
  EXPECT_EQ(out[0]["message"], "must be positive");
  EXPECT_EQ(out[1]["pointer"], "");
}

}  // namespace
}  // namespace funnelras::codec

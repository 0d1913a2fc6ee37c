#include "funnelras/param_table.h"

#include <cmath>
#include <stdexcept>
#include <type_traits>

#include "text.h"

namespace funnelras {

using internal::Short;

namespace {

// The field's member of Params, read and written as a ParamValue.
template <auto kGroup, auto kMember>
ParamValue Get(const Params& params) {
  return params.*kGroup.*kMember;
}
template <auto kGroup, auto kMember>
void Set(Params& params, const ParamValue& value) {
  using Member = std::remove_cvref_t<decltype(params.*kGroup.*kMember)>;
  params.*kGroup.*kMember = std::get<Member>(value);
}
template <auto kGroup, auto kMember>
ParamField Field(ParamField field) {
  field.get = &Get<kGroup, kMember>;
  field.set = &Set<kGroup, kMember>;
  return field;
}

// The strategy travels as its name.
ParamValue GetStrategy(const Params& params) { return ToString(params.algorithm.strategy); }
void SetStrategy(Params& params, const ParamValue& value) {
  params.algorithm.strategy = StrategyFromString(std::get<std::string>(value)).value();
}

// So does the early-window rule.
ParamValue GetEarlyWindow(const Params& params) {
  return ToString(params.circumvent.early_window);
}
void SetEarlyWindow(Params& params, const ParamValue& value) {
  params.circumvent.early_window = EarlyWindowFromString(std::get<std::string>(value)).value();
}

template <typename Enum, std::size_t N>
std::vector<std::string_view> NamesOf(const Enum (&values)[N]) {
  std::vector<std::string_view> names;
  for (Enum value : values) names.emplace_back(ToString(value));
  return names;
}

constexpr ParamBound kPositive{0.0, false};
constexpr ParamBound kNonNegative{0.0, true};

// A row names only what it sets; GCC 12 warns about every member a designated initializer leaves
// at its default, which is the point of designated initializers (fixed in GCC 13).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
std::vector<ParamField> MakeTable() {
  return {
      Field<&Params::verify, &VerifyParams::clearance>(
          {.group = "verify",
           .name = "clearance",
           .label = "clearance",
           .lower = kNonNegative,
           .unit = "state units",
           .help = "the smallest gap a success must keep from every obstacle (grown by the "
                   "robot's radius) and from the state-space faces, over the continuous "
                   "trajectory; obstacles are closed, a touch is a hit; Algorithm 1 treats "
                   "closer than this as a hit",
           .default_note = "0.001 × the state space's longest side",
           .default_per_longest_side = kDefaultClearanceFraction,
           .slider = {0.0, 0.5, 0.001, false}}),
      Field<&Params::robot, &RobotParams::radius>(
          {.group = "robot",
           .name = "radius",
           .label = "radius",
           .lower = kNonNegative,
           .unit = "state units",
           .help = "the robot as a disc: obstacles grow and the state-space faces move in by "
                   "this much (0: a point, as in the paper)",
           .slider = {0.0, 1.0, 0.01, false},
           .omit_default = true}),
      Field<&Params::funnel, &FunnelParams::rho0>(
          {.group = "funnel",
           .name = "rho0",
           .label = "ρ₀",
           .lower = kPositive,
           .upper = {1.0, true},
           .rule_note = ": with ρ0 = 1 the funnel starts as the whole state space",
           .unit = "fraction of the box",
           .help = "initial funnel width ρ(0), relative to the state-space box (1 = the whole "
                   "box; at most 1)",
           .slider = {0.05, 1.0, 0.01, false}}),
      // Below ρ0 ≤ 1; the bound of eqn:perform, which depends on the arena, is Validate()'s.
      Field<&Params::funnel, &FunnelParams::rho_inf>(
          {.group = "funnel",
           .name = "rho_inf",
           .label = "ρ∞",
           .lower = kPositive,
           .upper = {1.0, false},
           .unit = "fraction of the box",
           .help = "final funnel width; must be small enough that the funnel ends inside the "
                   "target (the arena sets the bound: POST /api/v1/bounds)",
           .slider = {0.001, 0.2, 0.001, true}}),
      Field<&Params::funnel, &FunnelParams::decay>(
          {.group = "funnel",
           .name = "decay",
           .label = "decay l",
           .lower = kPositive,
           .rule_note = ": with l = 0 the funnel never closes onto the target",
           .unit = "1/s",
           .help = "exponential decay rate of ρ(t) = (ρ₀ − ρ∞) e^(−l t) + ρ∞",
           .slider = {0.05, 5.0, 0.01, false}}),
      Field<&Params::controller, &ControllerParams::gain>(
          {.group = "controller",
           .name = "gain",
           .label = "gain k̂",
           .lower = kPositive,
           .unit = "state units²/s",
           .help = "feedback gain k̂ of the funnel controller v = k̂ ξ̂ ε̂ − ½ γ̇_d ê",
           .slider = {0.05, 20.0, 0.01, true}}),
      Field<&Params::controller, &ControllerParams::input_limit>(
          {.group = "controller",
           .name = "input_limit",
           .label = "input limit",
           .lower = kNonNegative,
           .rule_note = " (0: no limit)",
           .unit = "input units",
           .help = "largest |u_k| the actuators allow (0: no limit). Synthesis raises the "
                   "circumvent smoothness k (×4 up to 1) and the margin δt (×2 up to 8×) until "
                   "the largest input is under it; a run that cannot get there fails, saying "
                   "the lowest peak found",
           .slider = {0.0, 2000.0, 1.0, false},
           .omit_default = true}),
      Field<&Params::circumvent, &CircumventParams::smoothness>(
          {.group = "circumvent",
           .name = "smoothness",
           .label = "smoothness k",
           .lower = kPositive,
           .help = "shape k of the circumvent's bump: small k gives a nearly rectangular bump with "
                   "steep edges (≈ 4.5 k r s) and large inputs",
           .slider = {0.0001, 1.0, 0.0001, true}}),
      Field<&Params::circumvent, &CircumventParams::margin_height>(
          {.group = "circumvent",
           .name = "margin_height",
           .label = "margin δB",
           .lower = kNonNegative,
           .unit = "state units",
           .help = "extra height of the circumvent beyond the obstacle",
           .slider = {0.0, 1.0, 0.01, false}}),
      Field<&Params::circumvent, &CircumventParams::margin_time>(
          {.group = "circumvent",
           .name = "margin_time",
           .label = "margin δt",
           .lower = kPositive,
           .rule_note = " (δt ∈ R+)",
           .unit = "s",
           .help = "time margin added on both sides of the hit window",
           .slider = {0.01, 1.0, 0.01, false}}),
      {.group = "circumvent",
       .name = "early_window",
       .label = "early window",
       .help = "a hit before δt, whose window would open before the run starts. clip: where "
               "the printed bump would leave the start outside the funnel at t = 0, the window "
               "opens at t = 0 instead; paper: always as printed, centred on the hit, so the "
               "bump has risen by t = 0 and a start beside the obstacle lies outside the funnel",
       .choices = NamesOf(kEarlyWindows),
       .omit_default = true,
       .get = &GetEarlyWindow,
       .set = &SetEarlyWindow},
      Field<&Params::adaptation, &AdaptationParams::mu>(
          {.group = "adaptation",
           .name = "mu",
           .label = "μ",
           .lower = kPositive,
           .unit = "state units",
           .help = "how far the adaptive funnel opens beyond the obstacle; must be smaller "
                   "than the widest gap beside each obstacle (the arena sets the bound)",
           .slider = {0.001, 3.0, 0.001, true}}),
      Field<&Params::adaptation, &AdaptationParams::kappa>(
          {.group = "adaptation",
           .name = "kappa",
           .label = "κ",
           .lower = kPositive,
           .unit = "1/s",
           .help = "decay rate of the adaptive term α",
           .slider = {0.01, 5.0, 0.01, false}}),
      Field<&Params::adaptation, &AdaptationParams::theta0>(
          {.group = "adaptation",
           .name = "theta0",
           .label = "θ₀",
           .lower = kPositive,
           .unit = "state units²/s",
           .help = "gain of the adaptive law α̇ = θ/(ψ + α) − κ α",
           .slider = {0.001, 2.0, 0.001, true}}),
      Field<&Params::adaptation, &AdaptationParams::sign_sharpness>(
          {.group = "adaptation",
           .name = "sign_sharpness",
           .label = "sign sharpness",
           .lower = kPositive,
           .unit = "1/state unit",
           .help = "sharpness s of sign ψ ≈ tanh(s ψ) (README, \"The paper's errata\", Erratum 6)",
           .slider = {1.0, 200.0, 0.5, true}}),
      Field<&Params::smooth_max, &SmoothMaxParams::nu>(
          {.group = "smooth_max",
           .name = "nu",
           .label = "ν",
           .lower = kPositive,
           .unit = "1/state unit",
           .help = "sharpness of the smooth max / min (log-sum-exp); smax(a,a) = a + ln2/ν",
           .slider = {1.0, 500.0, 0.5, true}}),
      {.group = "algorithm",
       .name = "strategy",
       .label = "strategy",
       .help = "how Algorithm 1 picks each circumvent. paper: first-entry component, side forced "
               "for walls and random otherwise; projection: deterministic windows while the "
               "other components are inside the obstacle's projection, merged per obstacle "
               "(the paper's rule if that fails); search: best-first search over both; guided: a grid "
               "A* through the free space, one funnel per leg between its waypoints",
       .choices = NamesOf(kStrategies),
       .get = &GetStrategy,
       .set = &SetStrategy},
      // 0 is the plain funnel controller, no circumvent: a failure names the iteration cap.
      Field<&Params::algorithm, &AlgorithmParams::max_iterations>(
          {.group = "algorithm",
           .name = "max_iterations",
           .label = "max iterations",
           .lower = kNonNegative,
           .unit = "iterations",
           .help = "iteration cap of Algorithm 1 per attempt",
           .slider = {1.0, 200.0, 1.0, false}}),
      Field<&Params::algorithm, &AlgorithmParams::restarts>(
          {.group = "algorithm",
           .name = "restarts",
           .label = "restarts",
           .lower = kNonNegative,
           .unit = "attempts",
           .help = "fresh attempts (new random sides) after a failed one",
           .slider = {0.0, 50.0, 1.0, false}}),
      Field<&Params::algorithm, &AlgorithmParams::seed>(
          {.group = "algorithm",
           .name = "seed",
           .label = "seed",
           .lower = kNonNegative,
           .help = "random seed: the same seed gives the same answer",
           .slider = {0.0, 1000.0, 1.0, false}}),
      Field<&Params::algorithm, &AlgorithmParams::horizon>({.group = "algorithm",
                                                            .name = "horizon",
                                                            .label = "horizon",
                                                            .lower = kPositive,
                                                            .unit = "s",
                                                            .help = "simulation horizon",
                                                            .slider = {1.0, 100.0, 0.5, false}}),
  };
}
#pragma GCC diagnostic pop

double AsNumber(const ParamValue& value) {
  return std::visit(
      [](const auto& v) -> double {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::optional<double>>) {
          return v.value_or(0.0);
        } else if constexpr (std::is_same_v<T, std::string>) {
          return 0.0;
        } else {
          return static_cast<double>(v);
        }
      },
      value);
}

}  // namespace

std::string ParamField::pointer() const {
  return JsonPointer({"params", std::string(group), std::string(name)});
}

bool ParamField::integer() const {
  const ParamValue value = default_value();
  return std::holds_alternative<int>(value) || std::holds_alternative<std::uint64_t>(value);
}

const std::vector<ParamGroup>& ParamGroups() {
  static const std::vector<ParamGroup> kGroups = {
      {"verify", "Verdict"},        {"robot", "Robot"},           {"funnel", "Funnel"},
      {"controller", "Controller"}, {"circumvent", "Circumvent"}, {"adaptation", "Adaptation"},
      {"smooth_max", "Smooth max"}, {"algorithm", "Algorithm"}};
  return kGroups;
}

const std::vector<ParamField>& ParamTable() {
  static const std::vector<ParamField> kTable = MakeTable();
  return kTable;
}

const ParamField& FindParam(std::string_view pointer) {
  for (const auto& field : ParamTable()) {
    if (field.pointer() == pointer) return field;
  }
  throw std::out_of_range("no parameter at " + std::string(pointer));
}

std::string RangeRule(const ParamField& field) {
  const bool has_lower = std::isfinite(field.lower.value);
  const bool has_upper = std::isfinite(field.upper.value);
  std::string rule;
  if (has_lower && has_upper) {
    rule = std::string("must be in ") + (field.lower.inclusive ? "[" : "(") +
           Short(field.lower.value) + ", " + Short(field.upper.value) +
           (field.upper.inclusive ? "]" : ")");
  } else if (has_lower && field.lower.value == 0.0) {
    rule = field.lower.inclusive ? "must not be negative" : "must be positive";
  } else if (has_lower) {
    rule = (field.lower.inclusive ? "must be at least " : "must be greater than ") +
           Short(field.lower.value);
  } else if (has_upper) {
    rule = (field.upper.inclusive ? "must be at most " : "must be less than ") +
           Short(field.upper.value);
  } else if (!field.choices.empty()) {
    rule = "must be one of:";
    for (std::size_t k = 0; k < field.choices.size(); ++k) {
      rule += (k == 0 ? " " : ", ") + std::string(field.choices[k]);
    }
  }
  return rule + std::string(field.rule_note);
}

std::optional<std::string> RangeProblem(const ParamField& field, const ParamValue& value) {
  if (const auto* name = std::get_if<std::string>(&value)) {
    for (const auto& choice : field.choices) {
      if (choice == *name) return std::nullopt;
    }
    return RangeRule(field) + " (got \"" + *name + "\")";
  }
  if (const auto* optional = std::get_if<std::optional<double>>(&value); optional && !*optional) {
    return std::nullopt;
  }
  const double number = AsNumber(value);
  if (!std::isfinite(number)) return "must be a finite number";
  const bool above =
      field.lower.inclusive ? number >= field.lower.value : number > field.lower.value;
  const bool below =
      field.upper.inclusive ? number <= field.upper.value : number < field.upper.value;
  if (above && below) return std::nullopt;
  return RangeRule(field) + " (got " + Short(number) + ")";
}

std::optional<std::string> RangeProblem(const Params& params, std::string_view pointer) {
  const ParamField& field = FindParam(pointer);
  return RangeProblem(field, field.get(params));
}

void CheckRanges(const Params& params, FieldErrors& errors) {
  for (const auto& field : ParamTable()) {
    if (auto problem = RangeProblem(field, field.get(params))) {
      errors.Add(field.pointer(), std::move(*problem));
    }
  }
}

}  // namespace funnelras

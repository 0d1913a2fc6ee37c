#pragma once
// The scenario's params, one row per field: where it lives in the format and in `Params`, its
// default, its valid range, its unit and its meaning. Everything else is made from this table:
// the range checks of Validate(), the codec's decoder and encoder, the OpenAPI schema and the
// studio's parameter panel (served by the API). Rules that tie several fields together
// (ρ∞ against eqn:perform's bound, μ against the arena) stay with Validate().

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "funnelras/error.h"
#include "funnelras/scenario.h"

namespace funnelras {

/// A field's value, of its member's type: a real, an optional real (unset: a default computed
/// from the arena, as the clearance's), an int, an unsigned 64-bit integer (the seed), or the
/// name of one of the field's choices (the strategy).
using ParamValue = std::variant<double, std::optional<double>, int, std::uint64_t, std::string>;

inline constexpr double kNoParamBound = std::numeric_limits<double>::infinity();

/// One end of a valid range; an infinite value is no bound.
struct ParamBound {
  double value;
  bool inclusive;
};

/// The studio's slider for a field: a typical span (inside the valid range), its step, and
/// whether it moves in decades.
struct ParamSlider {
  double min = 0.0;
  double max = 1.0;
  double step = 0.01;
  bool log = false;
};

struct ParamField {
  std::string_view group;  // "funnel": the member of "params" and of Params
  std::string_view name;   // "rho0"
  std::string_view label;  // the paper's symbol, as the studio shows it: "ρ₀"
  ParamBound lower{-kNoParamBound, false};
  ParamBound upper{kNoParamBound, false};
  /// Said after the range in a range error: why the bound is there (": with l = 0 …").
  std::string_view rule_note;
  std::string_view unit;  // "1/s"; empty when dimensionless
  std::string_view help;
  /// For an optional real: what its computed default is, in words.
  std::string_view default_note;
  /// For an optional real whose default scales with the arena: that default as a fraction of
  /// the state space's longest side (0: none).
  double default_per_longest_side = 0.0;
  ParamSlider slider;
  std::vector<std::string_view> choices;  // the names a choice field takes, in order
  /// The encoder writes the field only when it differs from its default (an unset optional is
  /// never written), so the paper's examples round-trip unchanged.
  bool omit_default = false;
  ParamValue (*get)(const Params&) = nullptr;
  /// @pre `value` holds the alternative get() returns (a choice: one of `choices`).
  void (*set)(Params&, const ParamValue& value) = nullptr;

  /// "/params/funnel/rho0".
  std::string pointer() const;
  ParamValue default_value() const { return get(Params{}); }
  bool integer() const;
};

struct ParamGroup {
  std::string_view name;   // "funnel"
  std::string_view title;  // "Funnel"
};

/// The groups of params in the format's (and Params') order.
const std::vector<ParamGroup>& ParamGroups();
/// Every field, group by group in ParamGroups() order, in each group in Params' order.
const std::vector<ParamField>& ParamTable();
/// The field at `pointer` ("/params/funnel/rho0"). @throws std::out_of_range if there is none.
const ParamField& FindParam(std::string_view pointer);

/// The valid range in words: "must be positive", "must be in (0, 1]", followed by the rule
/// note; empty for a field without bounds or choices.
std::string RangeRule(const ParamField& field);
/// What is wrong with `value` for `field` by the field alone (not finite, outside the range,
/// not one of the choices), or nothing.
std::optional<std::string> RangeProblem(const ParamField& field, const ParamValue& value);
/// RangeProblem() of the field at `pointer` in `params`. @throws std::out_of_range as FindParam.
std::optional<std::string> RangeProblem(const Params& params, std::string_view pointer);
/// Adds RangeProblem() of every field of `params`, each at the field's pointer.
void CheckRanges(const Params& params, FieldErrors& errors);

}  // namespace funnelras

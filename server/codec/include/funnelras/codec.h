#pragma once
// JSON <-> engine values for the scenario format v1 ("funnel-ras/1") and the result format v1
// ("funnel-ras-result/1"). Every problem is reported with the RFC 6901 pointer of its field.

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "funnelras/error.h"
#include "funnelras/problem.h"
#include "funnelras/scenario.h"
#include "funnelras/synthesize.h"
#include "funnelras/verify.h"

namespace funnelras::codec {

inline constexpr const char* kScenarioFormat = "funnel-ras/1";
inline constexpr const char* kResultFormat = "funnel-ras-result/1";
/// The "where it works" map (funnelras map); the CLI writes it, the OpenAPI document holds its
/// schema.
inline constexpr const char* kMapFormat = "funnel-ras-map/1";
/// A result as lines of JSON (NDJSON), each written once it is final (ResultStream).
inline constexpr const char* kResultStreamFormat = "funnel-ras-result-stream/1";

/// Parses JSON text. Duplicate keys in an object and nesting deeper than 64 levels are
/// refused (with the pointer of the key or of the container that goes too deep).
/// Takes time linear in the text's length, but for a factor log n on each key of an object of
/// n keys.
/// @throws ScenarioError with pointer "" and the byte position for a syntax error.
nlohmann::json ParseJson(std::string_view text);

/// Decodes a scenario: types, sizes, unknown fields (errors, never ignored), missing
/// required fields, then the engine's Validate(). Collects every problem it can before
/// throwing (at most 200, then one note at pointer ""). @throws ScenarioError.
/// Required: model, state_space, target, starts (at least one). Optional: format (equal to
/// kScenarioFormat when present), name, description, target.eta, obstacles (ids default to
/// "obstacle-<index>" and must be unique), params and every field in it (defaults of
/// scenario.h), the model's catalogue parameters (defaults of ModelCatalog(), all of them
/// written into ModelSpec::parameters). Counts accept 3.0 as 3 but not 2.5.
Scenario ScenarioFromJson(const nlohmann::json& json);

/// Decodes a scenario as ScenarioFromJson does and makes its Problem, checking it once (by
/// Problem::Make) instead of once here and again in Synthesize. @throws ScenarioError.
Problem ProblemFromJson(const nlohmann::json& json);

/// Encodes a scenario with every parameter written out (defaults included).
nlohmann::json ScenarioToJson(const Scenario& scenario);

struct ResultJsonOptions {
  /// Trajectories are thinned for display, the same samples kept for t, x, u and the funnel:
  /// every sample the error-bounded thinning keeps (ThinPath with path_tolerance, so the
  /// drawn polyline stays within trajectory.tolerance of the continuous path), and over
  /// (max_samples − 1) / 2 equal time buckets each bucket's first sample and its largest
  /// max|u_k|, so input peaks survive. Values below 3 count as 3.
  std::size_t max_samples = 2000;
  /// The thinning's tolerance as a fraction of the state space's longest side: a quarter of
  /// the default clearance, so the drawing never crosses an obstacle the path clears.
  double path_tolerance = 2.5e-4;
  bool include_iteration_trajectories = false;
  /// A cap on the answer's size, 0 for none: at most this many numbers in the runs'
  /// trajectories and funnels together, a kept sample writing its state, its input and both
  /// funnel bounds (the times, the log and the iteration trajectories are not counted). When
  /// the samples kept above would exceed it, every run over a common count N is thinned to N
  /// samples (the largest N that fits, at least 3), shared by the input plots' buckets and the
  /// error-bounded thinning, its chords farthest from the path split first; its
  /// trajectory.tolerance states the larger deviation. The result then says so: "thinned"
  /// {max_samples: N, max_numbers, reason} and a warning.
  std::size_t max_numbers = 0;
  /// What sets max_numbers, named in the answer when it binds (the server's flag).
  std::string max_numbers_source;
};

/// Encodes a synthesis result. No NaN or infinity is ever written: a missing number is null
/// only where the format allows it (reach_time, min_clearance without obstacles, reason).
/// @throws std::logic_error for a non-finite number elsewhere or sample counts that disagree
/// (bugs upstream, never papered over).
nlohmann::json ResultToJson(const Scenario& scenario, const SynthesisResult& result,
                            const ResultJsonOptions& options = {});

/// The document ResultToJson makes, as JSON text written straight from the result, with no
/// tree for the samples (what the command line and the server answer with; README, "Figures").
/// `indent` is dump's (< 0 compact); strings that are not UTF-8 get U+FFFD, as dump's
/// error_handler_t::replace gives. The text parses to ResultToJson's document exactly, and is
/// its dump byte for byte but where a number's shortest form (std::to_chars) is shorter than
/// what nlohmann's Grisu2 writes (0.7719221 for its 0.7719221000000001: the same double).
/// @throws std::logic_error as ResultToJson does.
std::string WriteResultJson(const Scenario& scenario, const SynthesisResult& result,
                            const ResultJsonOptions& options = {}, int indent = -1);

/// A result document written as NDJSON lines (kResultStreamFormat), each as soon as its part is
/// final, so a client draws the first run before the last is computed:
///   {"format": "funnel-ras-result-stream/1", "result": {"format", "name"}, "runs": N}
///   {"index": k, "run": {…}}                  once per run, k = 0 … N − 1 in order
///   {"end": {"stopped", "thinned"?, "timing", "warnings"}}
/// The result is head.result's members, "runs" (the runs in index order) and end's members:
/// the very document WriteResultJson writes (each run's text is its text), but where the
/// response cap binds. Each run's line is written before the next run exists, so the cap
/// (options.max_numbers) is shared out evenly, max_numbers / N numbers a run, and a run the
/// whole answer would have kept whole may be thinned; "thinned" then names the largest count
/// a run was thinned to. A stream cut short by an error after its first line ends with
/// {"problem": {problem+json}} instead of the end line.
class ResultStream {
 public:
  /// `runs`: how many the result will hold (one per start).
  ResultStream(const Scenario& scenario, std::size_t runs, const ResultJsonOptions& options);

  /// The first line (each line ends in '\n').
  std::string Head() const;
  /// The line of run `index`. @pre index is the count of runs written so far.
  /// @throws std::logic_error as WriteResultJson does.
  std::string Run(std::size_t index, const RunResult& run);
  /// The last line. @pre every run written. @throws std::logic_error as WriteResultJson does.
  std::string End(const SynthesisResult& result) const;
  /// The line that ends a stream cut short: {"problem": problem}.
  static std::string Problem(const nlohmann::json& problem);

 private:
  std::string name_;
  std::size_t runs_;
  ResultJsonOptions options_;  // max_numbers: the whole answer's cap
  ResultJsonOptions per_run_;  // max_numbers: one run's share
  std::vector<int> constrained_;
  double tolerance_ = 0.0;
  std::size_t written_ = 0, numbers_ = 0, capped_samples_ = 0;
};

/// Decodes, from a result document (funnel-ras-result/1), what a result's runs draw: per run
/// the status, the reason, trajectory.t and trajectory.x, funnel.lower and funnel.upper (on
/// the trajectory's times). Other fields are not read. Checks sizes against the scenario's
/// model (x rows of the state size, bounds of the constrained size), that every number is
/// finite and that times do not go back. `pointer` prefixes every error's pointer ("/result"
/// in a request body). @throws ScenarioError with every problem found (at most 50).
SynthesisResult ResultFromJson(const nlohmann::json& json, const Scenario& scenario,
                               const std::string& pointer = "");

/// The parameter table (param_table.h) as the API serves it: {"groups": [{name, title,
/// fields: [{name, pointer, label, kind (real | integer | choice), unit, help, rule, schema,
/// default, default_note?, default_per_longest_side?, slider? {min, max, step, log}}]}]}.
/// `schema` is the field's JSON Schema (type, range, enum, default), the one ParamsSchema()
/// gives it; `default` is null where it is computed from the arena (see default_note).
nlohmann::json ParamTableToJson();

/// The JSON Schema of a scenario's "params" object, made from the parameter table.
nlohmann::json ParamsSchema();

/// The model catalogue: {"models": [{kind, description, state_size, constrained, parameters:
/// [{name, default, description}], state_names, input_names}]}. A kind whose size the user
/// picks has state_size and constrained null and a "dimension": {minimum, maximum, description}.
nlohmann::json ModelsToJson();

/// The [{"pointer", "message"}] list that goes under "errors" in problem+json bodies.
nlohmann::json ErrorsToJson(const std::vector<FieldError>& errors);

}  // namespace funnelras::codec

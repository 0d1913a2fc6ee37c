// The engine checked against the independent oracle of tests/oracle/: the same closed loop
// re-simulated in physical coordinates with its own funnel, models, geometry and a continuous
// minimum-clearance search. Label `oracle` (ctest -L oracle).
#include "oracle/oracle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "arenas.h"
#include "funnelras/synthesize.h"
#include "funnelras/verify.h"
#include "test_util.h"

namespace funnelras {
namespace {

using oracle::ClosedLoopOracle;
using oracle::OracleOptions;
using oracle::OracleReport;
using testing::Vec;

double LongestSide(const Scenario& s) {
  return (s.state_space.upper - s.state_space.lower).maxCoeff();
}

double Ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since)
      .count();
}

/// The largest |x_oracle(t) − x_engine(t)|∞ at the engine's samples, and where.
struct Agreement {
  double worst = 0.0;
  double at = 0.0;
  double worst_off_edges = 0.0;  // at samples more than 0.01 s from every window edge
};
Agreement Compare(const ClosedLoopOracle& oracle, const RunResult& run) {
  Agreement a;
  const Trajectory& tr = run.trajectory;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    const double d = (oracle.StateAt(tr.t[k]) - tr.x[k]).cwiseAbs().maxCoeff();
    if (d > a.worst) {
      a.worst = d;
      a.at = tr.t[k];
    }
    bool near_edge = false;
    for (const Circumvent& c : run.circumvents) {
      near_edge = near_edge || std::abs(tr.t[k] - c.active_begin()) < 0.01 ||
                  std::abs(tr.t[k] - c.active_end()) < 0.01;
    }
    if (!near_edge) a.worst_off_edges = std::max(a.worst_off_edges, d);
  }
  return a;
}

/// The oracle's replay of one run: to the end of the engine's trajectory (what the run's
/// metrics describe) and on to the horizon (what a success promises: the engine may stop early
/// once it has certified that x stays in T).
struct Replayed {
  OracleReport run;      // over [0, the engine's last sample]
  OracleReport horizon;  // over [0, params.algorithm.horizon]
};
Replayed ReplayRun(const Scenario& s, const RunResult& run) {
  ClosedLoopOracle oracle(s, run.circumvents);
  oracle.Integrate(run.start, std::max(s.params.algorithm.horizon, run.trajectory.t_end()));
  return {oracle.Report(run.trajectory.t_end()), oracle.Report()};
}

/// What is wrong with a success, as the oracle sees it: empty when it is sound.
std::vector<std::string> Unsound(const Scenario& s, const Replayed& r) {
  std::vector<std::string> problems;
  const auto say = [&problems](const std::string& what, double value, double time) {
    char line[200];
    std::snprintf(line, sizeof line, "%s: %.9g at t = %.9g", what.c_str(), value, time);
    problems.emplace_back(line);
  };
  for (const OracleReport* report : {&r.run, &r.horizon}) {
    const char* span = report == &r.run ? "to the engine's end" : "to the horizon";
    if (!report->ok) {
      problems.push_back(std::string("the oracle cannot replay it ") + span + ": " +
                         report->failure);
      continue;
    }
    const double least = Clearance(s) - ClearanceTolerance(s);
    if (report->min_clearance < least) {
      say(std::string("clearance to ") + report->closest_obstacle + " " + span + " below " +
              std::to_string(least),
          report->min_clearance, report->min_clearance_time);
    }
    if (report->face_clearance < 0.0) {
      say(std::string("leaves the state space ") + span, report->face_clearance,
          report->face_clearance_time);
    }
    if (!report->end_in_target) {
      say(std::string("ends outside the target ") + span + ", x_0", report->end_state[0],
          report->t_end);
    }
  }
  return problems;
}

// --- The oracle reproduces the engine where both are right ----------------------------------

TEST(OracleTest, ReproducesTheEngineOnThePaperCases) {
  // The engine integrates ε at rel 1e-6, abs 1e-7; the oracle x at 1e-12. Measured: the states
  // agree to 7.4e-5 at worst (paper-fig's first two starts, at t = 0.938 on the rising edge of the
  // upper circumvent, where the bound falls by 3 within ~5e-4 s and a timing difference of
  // 1e-7 s moves y by 1e-4; the gap decays over the next second), to 1.6e-5 more than 0.01 s
  // from every window edge, and to 6e-9 at the end, where the funnel has contracted both onto
  // the same point. The bounds leave a margin of 6 and more over those figures; a wrong sign or
  // a missing term anywhere in the law moves the state by far more than 1e-2.
  // With the current's drift (omnidirectional_current at its defaults), which the law does
  // not know, the figures are 1.2e-5 and 4e-6.
  std::vector<Scenario> cases = {testing::PaperFig(), testing::Task1(), testing::Task2(),
                                 testing::Task3()};
  for (Scenario s : {testing::PaperFig(), testing::Task1()}) {
    s.name += "+current";
    s.model.kind = "omnidirectional_current";
    cases.push_back(std::move(s));
  }
  int runs = 0;
  for (const Scenario& s : cases) {
    const SynthesisResult r = Synthesize(s);
    const double side = LongestSide(s);
    for (std::size_t j = 0; j < r.runs.size(); ++j) {
      const RunResult& run = r.runs[j];
      ASSERT_EQ(run.status, RunStatus::kSuccess) << s.name << " start " << j << ": " << run.reason;
      ClosedLoopOracle oracle(s, run.circumvents);
      ASSERT_TRUE(oracle.Integrate(run.start, run.trajectory.t_end()))
          << s.name << " start " << j << ": " << oracle.failure();
      const Agreement a = Compare(oracle, run);
      const double end_gap =
          (oracle.StateAt(run.trajectory.t_end()) - run.trajectory.x.back()).cwiseAbs().maxCoeff();
      const OracleReport report = oracle.Report();
      std::printf(
          "[ oracle ] %-17s start %zu: %zu circumvents, %ld steps; |x_oracle - x_engine| <= %.2g "
          "(t = %.4f), %.2g off the edges, %.2g at the end; min clearance oracle %.10f, "
          "engine %.10f\n",
          s.name.c_str(), j, run.circumvents.size(), report.steps, a.worst, a.at, a.worst_off_edges,
          end_gap, report.min_clearance, run.metrics.min_clearance.value_or(-1));
      EXPECT_LE(a.worst, 1e-4 * side) << s.name << " start " << j << " at t = " << a.at;
      EXPECT_LE(end_gap, 1e-7 * side) << s.name << " start " << j;
      EXPECT_TRUE(report.end_in_target) << s.name << " start " << j;
      EXPECT_GT(report.min_clearance, 0.0) << s.name << " start " << j;
      ++runs;
    }
  }
  EXPECT_EQ(runs, 10);
}

// --- The oracle sees what sampling misses ----------------------------------------------------

TEST(OracleTest, SeesTheGrazeAtPaperFigT3) {
  // From (0.5, 4.5) towards η = (4.25, 0.75) in [0, 5]², ê_x(0) = −ê_y(0) = −0.8 and both
  // errors obey the same law, so x + y = (γ_s,x + γ_s,y)/2 = 5 for all t: the free path runs
  // exactly through wall-2's corner (3, 2).
  Scenario s = testing::PaperFig();
  s.starts = {Vec({0.5, 4.5, 0.0})};
  const OracleReport report = oracle::Replay(s, {}, s.starts[0], s.params.algorithm.horizon);
  ASSERT_TRUE(report.ok) << report.failure;
  ASSERT_EQ(report.obstacles.size(), 3u);
  const oracle::ObstacleClearance& wall2 = report.obstacles[1];
  ASSERT_EQ(wall2.id, "wall-2");
  std::printf("[ oracle ] paper-fig T3 without circumvents: clearance to wall-2 %.3g at t = %.6f\n",
              wall2.clearance, wall2.time);
  EXPECT_LT(wall2.clearance, 1e-6);
  EXPECT_GT(wall2.clearance, -1e-6);  // a touch, not a crossing
  ClosedLoopOracle path(s, {});
  ASSERT_TRUE(path.Integrate(s.starts[0], wall2.time + 0.1)) << path.failure();
  const Vector at = path.StateAt(wall2.time);
  EXPECT_NEAR(at[0], 3.0, 1e-5);
  EXPECT_NEAR(at[0] + at[1], 5.0, 1e-9);
}

TEST(OracleTest, CatchesAnObstacleOnThePath) {
  const Scenario task1 = testing::Task1();
  const RunResult run = Synthesize(task1).runs[0];
  ASSERT_EQ(run.status, RunStatus::kSuccess) << run.reason;
  ASSERT_TRUE(Unsound(task1, ReplayRun(task1, run)).empty());

  // The block moved onto the trajectory, its centre where the robot is at t = 2 s.
  ClosedLoopOracle path(task1, run.circumvents);
  ASSERT_TRUE(path.Integrate(run.start, run.trajectory.t_end())) << path.failure();
  const Vector centre = path.StateAt(2.0).head(2);
  Scenario moved = task1;
  moved.obstacles = {testing::BoxObstacle("block", centre.array() - 0.5, centre.array() + 0.5)};
  const std::vector<std::string> on_path = Unsound(moved, ReplayRun(moved, run));
  ASSERT_FALSE(on_path.empty());
  EXPECT_NE(on_path.front().find("clearance to block"), std::string::npos) << on_path.front();

  // A corner 1e-4 beside the path just after a steep edge, where it runs at ~120 units/s (1 ms
  // after its fastest sample, the turn at the window's start): the oracle finds the closest
  // approach to within 1e-9. The box lies in
  // the quadrant on the normal's side, so for a straight path the corner is its closest point;
  // it is small and above the path, because just before the edge the path ran the other way
  // 1.6e-3 below.
  const Trajectory& tr = run.trajectory;
  std::size_t fastest = 0;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    if (tr.xdot[k].head(2).norm() > tr.xdot[fastest].head(2).norm()) fastest = k;
  }
  const double t_pass = tr.t[fastest] + 1e-3;
  const Vector p = path.StateAt(t_pass).head(2);
  const Vector ahead = path.StateAt(t_pass + 1e-7).head(2);
  const Vector behind = path.StateAt(t_pass - 1e-7).head(2);
  const double speed = (ahead - behind).norm() / 2e-7;
  const Eigen::Vector2d d =
      Eigen::Vector2d(ahead[0] - behind[0], ahead[1] - behind[1]).normalized();
  const Eigen::Vector2d n = Eigen::Vector2d(-d.y(), d.x()) * (d.x() < 0.0 ? -1.0 : 1.0);
  ASSERT_GT(n.y(), 0.9) << "the path no longer runs along x here: pick another point";
  constexpr double kGap = 1e-4;
  const Eigen::Vector2d corner = Eigen::Vector2d(p[0], p[1]) + kGap * n;
  const Eigen::Vector2d far =
      corner + Eigen::Vector2d(std::copysign(0.01, n.x()), std::copysign(0.01, n.y()));
  Scenario beside = task1;
  beside.obstacles.push_back(
      testing::BoxObstacle("beside", corner.cwiseMin(far), corner.cwiseMax(far)));
  const Replayed r = ReplayRun(beside, run);
  const oracle::ObstacleClearance& gap = r.run.obstacles.back();
  std::printf(
      "[ oracle ] corner %.0e beside the path at t = %.6f (speed %.0f): clearance %.12f "
      "at t = %.9f; the engine's samples say %.12f\n",
      kGap, t_pass, speed, gap.clearance, gap.time,
      ComputeMetrics(Problem::Make(beside), run.trajectory).min_clearance.value_or(-1.0));
  EXPECT_LE(gap.clearance, kGap + 1e-9);
  EXPECT_GE(gap.clearance, kGap - 1e-7);  // the path's curvature over ~1e-4 brings it nearer
  EXPECT_NEAR(gap.time, t_pass, 1e-5);
  EXPECT_FALSE(Unsound(beside, r).empty());
}

TEST(OracleTest, GeometryAgreesWithTheEngine) {
  // The oracle's signed distances, written from the shapes' data alone, against the engine's
  // own, on points inside, outside and near every kind of shape (the arena families draw no
  // polygon, so this is where the oracle's polygon is checked).
  std::vector<std::shared_ptr<const Shape>> shapes = {
      std::make_shared<BoxShape>(Vec({1.0, 2.0}), Vec({1.5, 4.0})),
      std::make_shared<BoxShape>(Vec({0.0, 1.0, 2.0}), Vec({1.0, 1.5, 4.0})),
      std::make_shared<BallShape>(Vec({2.0, 2.0}), 0.7),
      std::make_shared<BallShape>(Vec({1.0, 2.0, 3.0, 0.5}), 0.4),
      std::make_shared<PolygonShape>(std::vector<Eigen::Vector2d>{
          {0.0, 0.0}, {2.0, 0.2}, {2.5, 1.5}, {1.0, 2.5}, {-0.5, 1.0}}),
      // Given clockwise: the oracle finds the orientation itself.
      std::make_shared<PolygonShape>(
          std::vector<Eigen::Vector2d>{{3.0, 3.0}, {3.5, 4.0}, {4.5, 3.2}})};
  arenas::SplitMix64 rng(11);
  for (const auto& shape : shapes) {
    const Box around = shape->BoundingBox();
    double worst = 0.0;
    for (int k = 0; k < 4000; ++k) {
      Vector p(shape->dimension());
      for (Eigen::Index i = 0; i < p.size(); ++i) {
        const double pad = k % 2 == 0 ? 1.0 : 0.01;  // half the points close to the shape
        p[i] = rng.Uniform(around.lower[i] - pad, around.upper[i] + pad);
      }
      worst =
          std::max(worst, std::abs(oracle::SignedDistance(*shape, p) - shape->SignedDistance(p)));
    }
    EXPECT_LT(worst, 1e-12) << "shape kind " << static_cast<int>(shape->kind()) << " in "
                            << shape->dimension() << "-D";
  }
}

TEST(OracleTest, CornerGrazeArenasGraze) {
  // The family's promise, checked by the oracle: with no circumvent the closed loop passes the
  // box's corner within 1e-3 (the generator places it from the engine's samples, which agree
  // with the oracle to ~1e-6 there).
  arenas::SplitMix64 rng(5);
  const arenas::Family& family = arenas::FamilyNamed("corner-graze");
  for (int index = 0; index < 20; ++index) {
    const Scenario s = arenas::DrawValid(family, rng);
    ASSERT_EQ(s.obstacles.size(), 1u);
    const OracleReport free = oracle::Replay(s, {}, s.starts[0], s.params.algorithm.horizon);
    ASSERT_TRUE(free.ok) << index << ": " << free.failure;
    EXPECT_LE(free.min_clearance, 1e-3 + 1e-5) << "arena " << index;
  }
}

// --- Every success of the engine, replayed ---------------------------------------------------

TEST(OracleTest, EverySuccessIsSound) {
  // Arenas per family, 1000 in all: the 4-D cubes and the families whose draw already runs
  // synthesis (task*-like, corner-graze, steep-edge) cost the most.
  const std::map<std::string, int> per_family = {
      {"boxes", 110},        {"discs", 110},    {"walls", 110},      {"corridors", 110},
      {"cubes-3d", 90},      {"cubes-4d", 80},  {"task1-like", 100}, {"task3-like", 100},
      {"corner-graze", 110}, {"steep-edge", 80}};
  constexpr int kSearchEvery = 5;  // search on every 5th arena of a family
  // FUNNELRAS_ORACLE_FRACTION=0.1 runs a tenth of each family, for a quick look;
  // FUNNELRAS_ORACLE_THREADS sets the workers (default: 2, or fewer cores).
  const char* fraction_env = std::getenv("FUNNELRAS_ORACLE_FRACTION");
  const double fraction = fraction_env != nullptr ? std::atof(fraction_env) : 1.0;
  const char* threads_env = std::getenv("FUNNELRAS_ORACLE_THREADS");
  const int threads =
      std::max(1, threads_env != nullptr
                      ? std::atoi(threads_env)
                      : std::min(2, static_cast<int>(std::thread::hardware_concurrency())));
  const auto t_suite = std::chrono::steady_clock::now();

  // The jobs, drawn in order (each family from its own seed, so one family's count never
  // changes another's arenas): every arena with the paper's rule and projection, every 5th
  // with search too, and every 10th 2-D one once more with a robot of radius 0.05 (the oracle
  // measures from the obstacles as drawn, the engine grows them).
  struct Job {
    std::string family;
    int index;
    std::string label;
    Scenario scenario;
  };
  std::vector<Job> jobs;
  int arenas_total = 0;
  std::uint64_t family_seed = 0x0AC1E5EEDULL;
  for (const arenas::Family& family : arenas::Families()) {
    arenas::SplitMix64 rng(family_seed++);
    const int count =
        std::max(1, static_cast<int>(std::lround(fraction * per_family.at(family.name))));
    for (int index = 0; index < count; ++index) {
      const Scenario base = arenas::DrawValid(family, rng);
      ++arenas_total;
      struct Variant {
        Strategy strategy;
        double radius;
      };
      std::vector<Variant> variants = {{Strategy::kPaper, 0.0}, {Strategy::kProjection, 0.0}};
      if (index % kSearchEvery == 0) variants.push_back({Strategy::kSearch, 0.0});
      if (index % 10 == 7 && base.model.kind == "omnidirectional") {
        variants.push_back({Strategy::kPaper, 0.05});
      }
      for (const Variant& variant : variants) {
        Scenario s = base;
        s.params.algorithm.strategy = variant.strategy;
        s.params.robot.radius = variant.radius;
        if (!Validate(s).empty() || StartProblem(s, 0)) continue;
        jobs.push_back(
            {family.name, index,
             std::string(ToString(variant.strategy)) + (variant.radius > 0.0 ? " r=0.05" : ""),
             std::move(s)});
      }
    }
  }

  // Synthesis and replay on `threads` workers (the engine and the oracle share no state
  // between runs); the results are tallied in job order, so the report does not depend on
  // the scheduling.
  struct Outcome {
    bool success = false;
    std::optional<double> engine_min;
    double engine_tolerance = 0.0;
    Replayed replayed;
    double synthesis_ms = 0.0, oracle_ms = 0.0;
  };
  std::vector<Outcome> outcomes(jobs.size());
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t j = next++; j < jobs.size(); j = next++) {
      const Scenario& s = jobs[j].scenario;
      Outcome& o = outcomes[j];
      auto t0 = std::chrono::steady_clock::now();
      const RunResult run = Synthesize(s).runs[0];
      o.synthesis_ms = Ms(t0);
      o.success = run.status == RunStatus::kSuccess;
      if (!o.success) continue;
      o.engine_min = run.metrics.min_clearance;
      o.engine_tolerance = run.metrics.clearance_tolerance;
      t0 = std::chrono::steady_clock::now();
      o.replayed = ReplayRun(s, run);
      o.oracle_ms = Ms(t0);
    }
  };
  std::vector<std::thread> workers;
  for (int k = 1; k < threads; ++k) workers.emplace_back(work);
  work();
  for (std::thread& worker : workers) worker.join();

  struct Tally {
    int runs = 0, successes = 0, unsound = 0, disagreements = 0;
    double synthesis_ms = 0.0, oracle_ms = 0.0;
  };
  std::map<std::string, std::map<std::string, Tally>> tallies;  // family → strategy
  int unsound_total = 0, disagreements_total = 0, successes_total = 0;
  double largest = 0.0;  // |oracle − engine| min clearance, beyond the run's tolerance or not
  std::string largest_where = "none";
  double tightest = std::numeric_limits<double>::infinity();  // smallest clearance of a success
  std::string tightest_where = "none";
  std::vector<std::string> reports;  // the first few problems, in full
  long most_steps = 0;               // the longest replay
  std::string most_steps_where = "none";
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const Job& job = jobs[j];
    const Outcome& o = outcomes[j];
    Tally& tally = tallies[job.family][job.label];
    ++tally.runs;
    tally.synthesis_ms += o.synthesis_ms;
    tally.oracle_ms += o.oracle_ms;
    if (!o.success) continue;
    ++tally.successes;
    ++successes_total;
    const Replayed& replayed = o.replayed;
    const std::string where =
        job.family + " #" + std::to_string(job.index) + " (" + job.label + ")";
    if (replayed.horizon.steps > most_steps) {
      most_steps = replayed.horizon.steps;
      most_steps_where = where;
    }
    const std::vector<std::string> problems = Unsound(job.scenario, replayed);
    if (!problems.empty()) {
      ++tally.unsound;
      ++unsound_total;
      if (reports.size() < 12) reports.push_back("unsound " + where + ": " + problems.front());
    }
    if (replayed.run.ok && replayed.horizon.min_clearance < tightest) {
      tightest = replayed.horizon.min_clearance;
      tightest_where = where + " to " + replayed.horizon.closest_obstacle +
                       " at t = " + std::to_string(replayed.horizon.min_clearance_time);
    }
    if (o.engine_min && replayed.run.ok) {
      const double gap = std::abs(replayed.run.min_clearance - *o.engine_min);
      char line[240];
      std::snprintf(line, sizeof line, "%s: oracle %.10f to %s at t = %.6f, engine %.10f ± %.2g",
                    where.c_str(), replayed.run.min_clearance,
                    replayed.run.closest_obstacle.c_str(), replayed.run.min_clearance_time,
                    *o.engine_min, o.engine_tolerance);
      if (gap > largest) {
        largest = gap;
        largest_where = line;
      }
      if (gap > o.engine_tolerance) {
        ++tally.disagreements;
        ++disagreements_total;
        if (reports.size() < 12) reports.push_back(std::string("metric off ") + line);
      }
    }
  }
  const double suite_s = Ms(t_suite) / 1000.0;

  std::printf(
      "[ oracle ] | family | strategy | runs | successes | unsound | metric off | synthesis s "
      "| oracle s |\n");
  double synthesis_ms = 0.0, oracle_ms = 0.0;
  for (const auto& [family, by_strategy] : tallies) {
    for (const auto& [strategy, t] : by_strategy) {
      std::printf("[ oracle ] | %s | %s | %d | %d | %d | %d | %.1f | %.1f |\n", family.c_str(),
                  strategy.c_str(), t.runs, t.successes, t.unsound, t.disagreements,
                  t.synthesis_ms / 1000.0, t.oracle_ms / 1000.0);
      synthesis_ms += t.synthesis_ms;
      oracle_ms += t.oracle_ms;
    }
  }
  std::printf(
      "[ oracle ] %d arenas, %d successes replayed: %d unsound, %d with min_clearance off by "
      "more than its clearance_tolerance; %.1f s on %d threads (synthesis %.1f s, oracle %.1f "
      "s)\n",
      arenas_total, successes_total, unsound_total, disagreements_total, suite_s, threads,
      synthesis_ms / 1000.0, oracle_ms / 1000.0);
  std::printf("[ oracle ] largest |oracle - engine| min clearance %.3g: %s\n", largest,
              largest_where.c_str());
  std::printf("[ oracle ] smallest clearance of a success %.3g: %s\n", tightest,
              tightest_where.c_str());
  std::printf("[ oracle ] longest replay %ld steps: %s\n", most_steps, most_steps_where.c_str());
  for (const std::string& line : reports) std::printf("[ oracle ] %s\n", line.c_str());
  RecordProperty("arenas", arenas_total);
  RecordProperty("successes", successes_total);
  RecordProperty("unsound", unsound_total);
  RecordProperty("metric_disagreements", disagreements_total);
  RecordProperty("largest_disagreement", std::to_string(largest));
  RecordProperty("largest_disagreement_where", largest_where);

  if (fraction >= 1.0) {
    EXPECT_GE(arenas_total, 1000);
  }
  EXPECT_EQ(unsound_total, 0) << "see the [ oracle ] lines above for the first cases";
  EXPECT_EQ(disagreements_total, 0)
      << "run.metrics.min_clearance must lie within run.metrics.clearance_tolerance of the "
         "oracle's continuous minimum; largest: "
      << largest_where;
}

// --- Guided runs, leg by leg -----------------------------------------------------------------

/// What the oracle makes of a chained run: the legs replayed from the run's leg data alone
/// (ChainOracle), compared with the engine's samples leg by leg, and what is wrong with the
/// run as a success (empty when it is sound).
struct ChainReplay {
  double worst = 0.0;  // largest |x_oracle − x_engine|∞ at the engine's samples
  double worst_at = 0.0;
  double min_clearance = std::numeric_limits<double>::infinity();  // to the engine's end
  std::string closest;
  long steps = 0;
  std::vector<std::string> problems;
};
ChainReplay ReplayChain(const Scenario& s, const RunResult& run) {
  ChainReplay r;
  std::vector<oracle::OracleLeg> data;
  for (const Leg& leg : run.legs) {
    data.push_back({leg.state_space, leg.target, leg.rho_inf, leg.circumvents, leg.t_begin,
                    leg.t_switch});
  }
  oracle::ChainOracle chain(s, data);
  const double until = run.legs.back().t_switch + s.params.algorithm.horizon;
  if (!chain.Integrate(run.start, until)) {
    r.problems.push_back("the oracle cannot replay it: " + chain.failure());
    return r;
  }
  const Trajectory& tr = run.trajectory;
  const double least = Clearance(s) - ClearanceTolerance(s);
  for (std::size_t k = 0; k < run.legs.size(); ++k) {
    const Leg& leg = run.legs[k];
    const std::string name = "leg " + std::to_string(k) + ": ";
    for (std::size_t j = leg.first_sample; j <= leg.last_sample; ++j) {
      const double d = (chain.StateAt(k, tr.t[j]) - tr.x[j]).cwiseAbs().maxCoeff();
      if (d > r.worst) {
        r.worst = d;
        r.worst_at = tr.t[j];
      }
    }
    const bool last = k + 1 == run.legs.size();
    const OracleReport to_switch = chain.Report(k, leg.t_switch);
    std::vector<OracleReport> reports = {to_switch};
    if (last) reports.push_back(chain.Report(k));
    for (const OracleReport& report : reports) {
      r.steps += report.steps;
      if (report.min_clearance < least) {
        r.problems.push_back(name + "clearance to " + report.closest_obstacle + " " +
                             std::to_string(report.min_clearance) + " at leg time " +
                             std::to_string(report.min_clearance_time));
      }
      if (report.face_clearance < 0.0) {
        r.problems.push_back(name + "leaves its state space by " +
                             std::to_string(-report.face_clearance));
      }
      if (!report.end_in_target) {
        r.problems.push_back(name + "ends outside its target at leg time " +
                             std::to_string(report.t_end));
      }
    }
    if (to_switch.min_clearance < r.min_clearance) {
      r.min_clearance = to_switch.min_clearance;
      r.closest = to_switch.closest_obstacle;
    }
  }
  if (!s.target.box.ContainsBox(run.legs.back().target)) {
    r.problems.push_back("the last leg's target is not in the scenario's");
  }
  return r;
}

TEST(OracleTest, GuidedRunsReplayLegByLeg) {
  // Seeded mazes of every maze family with the guided strategy, and Task 1 crossed by a chain
  // of three legs built by hand whose legs need circumvents (the guide's never do), so a leg's
  // α rises from 0 after the switch. Each success is replayed by the oracle from its legs'
  // data alone and must agree with the engine's samples and be sound; the engine's
  // min_clearance must lie within its tolerance of the oracle's.
  constexpr int kPerFamily = 6;
  struct Job {
    std::string where;
    Scenario scenario;
    std::optional<SynthesisResult> given;  // a hand-made chain, already solved
  };
  std::vector<Job> jobs;
  std::uint64_t family_seed = 0x6D1DEDULL;
  for (const arenas::Family& family : arenas::MazeFamilies()) {
    arenas::SplitMix64 rng(family_seed++);
    for (int index = 0; index < kPerFamily; ++index) {
      Scenario s = arenas::DrawValid(family, rng);
      s.params.algorithm.strategy = Strategy::kGuided;
      jobs.push_back({family.name + " #" + std::to_string(index), std::move(s), std::nullopt});
    }
  }
  std::vector<Box> targets;
  Scenario task1 = testing::Task1Chain(&targets);
  jobs.push_back({"task1 chain", task1, testing::HandChain(task1, targets)});

  struct Outcome {
    RunStatus status = RunStatus::kFailed;
    std::optional<RunResult> run;
    ChainReplay replay;
  };
  std::vector<Outcome> outcomes(jobs.size());
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t j = next++; j < jobs.size(); j = next++) {
      const Job& job = jobs[j];
      const RunResult run = job.given ? job.given->runs[0] : Synthesize(job.scenario).runs[0];
      outcomes[j].status = run.status;
      if (run.status != RunStatus::kSuccess) continue;
      outcomes[j].replay = ReplayChain(job.scenario, run);
      outcomes[j].run = run;
    }
  };
  std::vector<std::thread> workers;
  const int threads = std::min(2, std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
  for (int k = 1; k < threads; ++k) workers.emplace_back(work);
  work();
  for (std::thread& worker : workers) worker.join();

  int successes = 0, no_path = 0, legs = 0, circumvents = 0;
  double worst = 0.0, worst_metric = 0.0;
  std::string worst_where = "none", metric_where = "none";
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const Job& job = jobs[j];
    const Outcome& o = outcomes[j];
    if (o.status == RunStatus::kNoPath) ++no_path;
    if (o.status != RunStatus::kSuccess) continue;
    ++successes;
    const RunResult& run = *o.run;
    legs += static_cast<int>(run.legs.size());
    for (const Leg& leg : run.legs) circumvents += static_cast<int>(leg.circumvents.size());
    const ChainReplay& r = o.replay;
    EXPECT_TRUE(r.problems.empty()) << job.where << ": " << r.problems.front();
    const double side = LongestSide(job.scenario);
    EXPECT_LE(r.worst, 1e-4 * side) << job.where << " at t = " << r.worst_at;
    if (r.worst > worst) {
      worst = r.worst;
      worst_where = job.where + " at t = " + std::to_string(r.worst_at);
    }
    if (run.metrics.min_clearance && r.problems.empty()) {
      const double gap = std::abs(*run.metrics.min_clearance - r.min_clearance);
      EXPECT_LE(gap, run.metrics.clearance_tolerance)
          << job.where << ": engine " << *run.metrics.min_clearance << ", oracle "
          << r.min_clearance << " to " << r.closest;
      if (gap > worst_metric) {
        worst_metric = gap;
        metric_where = job.where;
      }
    }
  }
  std::printf(
      "[ oracle ] guided: %zu runs, %d successes (%d legs, %d circumvents), %d no path; largest "
      "|x_oracle - x_engine| %.3g (%s); largest |min clearance oracle - engine| %.3g (%s)\n",
      jobs.size(), successes, legs, circumvents, no_path, worst, worst_where.c_str(), worst_metric,
      metric_where.c_str());
  EXPECT_EQ(outcomes.back().status, RunStatus::kSuccess) << "the hand-made chain";
  EXPECT_GT(circumvents, 0);
  EXPECT_GE(successes + no_path, static_cast<int>(jobs.size()) - 1)
      << "the guided strategy failed on a maze it has a path through";
}

/// The figures behind OracleOptions' tolerance (see oracle.cpp): each paper case replayed at
/// 1e-10 to 1e-13 against 1e-14, at every engine sample. Run with
/// --gtest_also_run_disabled_tests --gtest_filter='*MeasureTolerance*'.
TEST(OracleTest, DISABLED_MeasureTolerance) {
  const std::vector<double> tolerances = {1e-10, 1e-11, 1e-12, 1e-13, 1e-14};
  for (const Scenario& s :
       {testing::PaperFig(), testing::Task1(), testing::Task2(), testing::Task3()}) {
    const SynthesisResult r = Synthesize(s);
    for (std::size_t j = 0; j < r.runs.size(); ++j) {
      const RunResult& run = r.runs[j];
      std::vector<std::unique_ptr<ClosedLoopOracle>> oracles;
      std::vector<OracleReport> reports;
      std::vector<double> ms;
      for (double tolerance : tolerances) {
        OracleOptions options;
        options.abs_tol = options.rel_tol = tolerance;
        const auto t0 = std::chrono::steady_clock::now();
        oracles.push_back(std::make_unique<ClosedLoopOracle>(s, run.circumvents, options));
        oracles.back()->Integrate(run.start, run.trajectory.t_end());
        reports.push_back(oracles.back()->Report());
        ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
      }
      std::printf("%s[%zu] engine agreement %.3g\n", s.name.c_str(), j,
                  Compare(*oracles.back(), run).worst);
      for (std::size_t k = 0; k < tolerances.size(); ++k) {
        double worst = 0.0;
        for (double t : run.trajectory.t) {
          worst = std::max(
              worst, (oracles[k]->StateAt(t) - oracles.back()->StateAt(t)).cwiseAbs().maxCoeff());
        }
        std::printf(
            "  %.0e: %5ld steps %5ld rejected %.1f ms, vs 1e-14: state %.2g, min clearance "
            "%.2g (%.12f)%s\n",
            tolerances[k], reports[k].steps, reports[k].rejected, ms[k], worst,
            std::abs(reports[k].min_clearance - reports.back().min_clearance),
            reports[k].min_clearance, reports[k].ok ? "" : reports[k].failure.c_str());
      }
    }
  }
}

/// The figures behind Report's accuracy (see oracle.h): the first successes of every family
/// replayed as usual and with 100 times denser steps (max_step 2e-4 instead of 0.02, 30 to 100
/// times the steps), so that no minimum can hide between samples of the dense one. Run with
/// --gtest_also_run_disabled_tests --gtest_filter='*MeasureClearanceSearch*'.
TEST(OracleTest, DISABLED_MeasureClearanceSearch) {
  double worst = 0.0;
  std::string where = "none";
  int runs = 0;
  std::uint64_t family_seed = 0x0AC1E5EEDULL;
  for (const arenas::Family& family : arenas::Families()) {
    arenas::SplitMix64 rng(family_seed++);
    for (int index = 0; index < 6; ++index) {
      const Scenario s = arenas::DrawValid(family, rng);
      const RunResult run = Synthesize(s).runs[0];
      if (run.status != RunStatus::kSuccess) continue;
      OracleOptions dense;
      dense.max_step = 2e-4;
      ClosedLoopOracle usual(s, run.circumvents), fine(s, run.circumvents, dense);
      usual.Integrate(run.start, run.trajectory.t_end());
      fine.Integrate(run.start, run.trajectory.t_end());
      const OracleReport a = usual.Report(), b = fine.Report();
      ++runs;
      for (std::size_t j = 0; j < a.obstacles.size(); ++j) {
        const double d = std::abs(a.obstacles[j].clearance - b.obstacles[j].clearance);
        if (d > worst) {
          worst = d;
          where = family.name + " #" + std::to_string(index) + " " + a.obstacles[j].id;
        }
      }
      if (std::abs(a.face_clearance - b.face_clearance) > worst) {
        worst = std::abs(a.face_clearance - b.face_clearance);
        where = family.name + " #" + std::to_string(index) + " faces";
      }
      std::printf("%s #%d: %ld and %ld steps, min clearance %.12f and %.12f\n", family.name.c_str(),
                  index, a.steps, b.steps, a.min_clearance, b.min_clearance);
    }
  }
  std::printf("%d runs: usual and dense replays differ by %.3g at most (%s)\n", runs, worst,
              where.c_str());
}

}  // namespace
}  // namespace funnelras

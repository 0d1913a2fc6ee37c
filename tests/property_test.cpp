// Seeded random arenas: every success passes the independent verifier, no outcome is a crash,
// no number is NaN, and the same seed gives the same answer.
#include <gtest/gtest.h>

#include <cmath>

#include "arenas.h"
#include "funnelras/synthesize.h"
#include "funnelras/verify.h"
#include "test_util.h"

namespace funnelras {
namespace {

using testing::Vec;

bool Finite(const Metrics& m) {
  return std::isfinite(m.max_abs_input) && std::isfinite(m.control_effort) &&
         std::isfinite(m.min_funnel_margin) &&
         (!m.min_clearance || std::isfinite(*m.min_clearance)) &&
         (!m.reach_time || std::isfinite(*m.reach_time));
}

TEST(PropertyTest, EverySuccessPassesTheVerifier) {
  arenas::SplitMix64 rng(20261213);
  int valid = 0, successes = 0, failures = 0, rejected = 0, invalid = 0;
  for (int index = 0; index < 300; ++index) {
    const Scenario s = arenas::PropertyArena(rng, index);
    if (!Validate(s).empty()) {
      ++invalid;
      EXPECT_THROW(Synthesize(s), ScenarioError);
      continue;
    }
    ++valid;
    SynthesisResult r;
    ASSERT_NO_THROW(r = Synthesize(s)) << s.name;
    const RunResult& run = r.runs[0];
    switch (run.status) {
      case RunStatus::kSuccess: {
        ++successes;
        const Verification v = Verify(Problem::Make(s), run);
        EXPECT_TRUE(v.ok()) << s.name << ": " << v.violations.front();
        break;
      }
      case RunStatus::kFailed:
        ++failures;
        EXPECT_FALSE(run.reason.empty()) << s.name;
        break;
      case RunStatus::kRejected:
        ++rejected;
        EXPECT_EQ(run.pointer, "/starts/0");
        break;
      case RunStatus::kStopped:
      case RunStatus::kNotAttempted:
        ADD_FAILURE() << s.name << ": stopped, with no stop condition given";
        break;
      case RunStatus::kNoPath:  // only the guided strategy answers it; these arenas use paper
        ADD_FAILURE() << s.name << ": no path, from a strategy that has no guide";
        break;
    }
    EXPECT_TRUE(Finite(run.metrics)) << s.name;
    for (const auto& u : run.trajectory.u) ASSERT_TRUE(u.allFinite()) << s.name;
  }
  // The sample is wide enough to exercise every outcome the property is about.
  EXPECT_GT(valid, 150);
  EXPECT_GT(successes, 75);
  RecordProperty("successes", successes);
  RecordProperty("failures", failures);
  std::printf("random arenas: %d valid (%d invalid), %d success, %d failed, %d rejected\n", valid,
              invalid, successes, failures, rejected);
}

TEST(PropertyTest, SameSeedSameAnswer) {
  arenas::SplitMix64 rng(99);
  for (int index = 0; index < 20; ++index) {
    const Scenario s = arenas::PropertyArena(rng, index);
    if (!Validate(s).empty()) continue;
    const RunResult a = Synthesize(s).runs[0];
    const RunResult b = Synthesize(s).runs[0];
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.reason, b.reason);
    ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
    if (!a.trajectory.empty()) {
      EXPECT_EQ(a.trajectory.x.back(), b.trajectory.x.back());
    }
  }
}

}  // namespace
}  // namespace funnelras

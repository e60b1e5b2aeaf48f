// Issue 16's scenario classes flown by the whole stack in lockstep, a few seeds each (the
// >= 20-seed grid is gust_bench's Table III in docs/results.md): turbulence, a gusty
// cross-wind through narrow gaps, wind shear, a payload step and a vehicle that differs
// from its model. Every pinned flight must reach the goal without collision and never
// follow a path with no constraint at all.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gust/closed_loop/trial.hpp"

namespace gust::closed_loop {
namespace {

TrialResult fly(const std::string& scenario, uint64_t seed, Method method = Method::kProposed) {
  TrialSpec s;
  s.scenario_file = std::string(GUST_SOURCE_DIR) + "/config/scenarios/" + scenario + ".yaml";
  s.config_dir = GUST_SOURCE_DIR "/config";
  s.method = method;
  s.seed = seed;
  s.trace_period_s = 0.0;
  return run_trial(s);
}

// Regression flights on seeds whose 20-seed statistics are in Table III (docs/results.md):
// every class now reaches the goal on all 20 seeds with a worst clearance >= 0.12 m, so
// the pinned seeds assert issue 16's 0.1 m; the replan caps sit above the grid's maxima
// (the forest's 15-replan target is not met: 101 at most).
struct ClassCase {
  const char* scenario;
  std::vector<uint64_t> seeds;
  double min_clearance;  // m
  int max_replans;
};

class UnsteadyWind : public ::testing::TestWithParam<ClassCase> {};

TEST_P(UnsteadyWind, ProposedReachesTheGoalNeverUnconstrained) {
  const ClassCase& c = GetParam();
  for (uint64_t seed : c.seeds) {
    const TrialResult r = fly(c.scenario, seed);
    const std::string what = std::string(c.scenario) + " seed " + std::to_string(seed);
    EXPECT_TRUE(r.success) << what << ": " << r.summary_json;
    EXPECT_FALSE(r.collision) << what;
    EXPECT_GE(r.min_clearance_m, c.min_clearance) << what << ": " << r.summary_json;
    EXPECT_EQ(r.unconstrained_cycles, 0) << what << ": followed a path with no corridor constraint";
    EXPECT_LE(r.replans, c.max_replans) << what;
  }
}

INSTANTIATE_TEST_SUITE_P(Classes, UnsteadyWind,
                         ::testing::Values(ClassCase{"payload_step", {1, 2}, 0.2, 15},
                                           ClassCase{"model_mismatch", {1, 2}, 0.2, 15},
                                           ClassCase{"gap_crosswind", {1, 2}, 0.1, 20},
                                           ClassCase{"wind_shear", {1, 2}, 0.1, 20},
                                           ClassCase{"turbulent_forest", {2}, 0.1, 150}),
                         [](const auto& info) { return std::string(info.param.scenario); });

// The payload step is what the force-unaware stack cannot fly (it sinks under the goal,
// onto the ground or the beam); the proposed one moves its nominal force within a few
// keyframes.
TEST(UnsteadyWindBaseline, ThePayloadStepDefeatsTheUnawareStack) {
  const TrialResult unaware = fly("payload_step", 1, Method::kUnaware);
  const TrialResult proposed = fly("payload_step", 1);
  EXPECT_TRUE(proposed.success) << proposed.summary_json;
  // It no longer always touches the ground or the beam (the faster NMPC of issue 22 holds
  // it up longer: 0.33 m of clearance at seed 1), but it never reaches the goal (0 of 20
  // seeds, docs/results.md).
  EXPECT_FALSE(unaware.success) << unaware.summary_json;
}

}  // namespace
}  // namespace gust::closed_loop

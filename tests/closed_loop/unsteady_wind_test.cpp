// Issue 16's scenario classes flown by the whole stack in lockstep, a few seeds each (the
// >= 20-seed grid is gust_bench's Table III in docs/results.md): turbulence, a gusty
// cross-wind through narrow gaps, wind shear, a payload step and a vehicle that differs
// from its model. Every flight must reach the goal without collision, keep the body
// >= 0.1 m from obstacles, and never follow a path with no constraint at all.
#include <gtest/gtest.h>

#include <string>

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

void expect_safe_success(const TrialResult& r, const std::string& what) {
  EXPECT_TRUE(r.success) << what << ": " << r.summary_json;
  EXPECT_FALSE(r.collision) << what;
  EXPECT_GE(r.min_clearance_m, 0.1) << what << ": " << r.summary_json;
  EXPECT_EQ(r.unconstrained_cycles, 0) << what << ": followed a path with no corridor constraint";
}

class UnsteadyWind : public ::testing::TestWithParam<const char*> {};

TEST_P(UnsteadyWind, ProposedReachesTheGoalSafely) {
  for (uint64_t seed : {1u, 2u}) {
    const TrialResult r = fly(GetParam(), seed);
    expect_safe_success(r, std::string(GetParam()) + " seed " + std::to_string(seed));
    EXPECT_LE(r.replans, 15) << GetParam() << " seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(Classes, UnsteadyWind,
                         ::testing::Values("turbulent_forest", "gap_crosswind", "wind_shear", "payload_step",
                                           "model_mismatch"));

// The payload step is what the force-unaware stack cannot fly (it sinks onto the ground
// or the beam); the proposed one moves its nominal force within a few keyframes.
TEST(UnsteadyWindBaseline, ThePayloadStepDefeatsTheUnawareStack) {
  const TrialResult unaware = fly("payload_step", 1, Method::kUnaware);
  const TrialResult proposed = fly("payload_step", 1);
  EXPECT_TRUE(proposed.success) << proposed.summary_json;
  EXPECT_GT(proposed.min_clearance_m, unaware.min_clearance_m) << unaware.summary_json;
}

}  // namespace
}  // namespace gust::closed_loop

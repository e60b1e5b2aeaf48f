// Issue 20's fault campaign in lockstep: the whole stack flies wind_corridor while a
// hostile or broken peer publishes on its topics (closed_loop/fault_plan.hpp). No fault may
// fly the vehicle into an obstacle; faults that end must not keep it from the goal.
#include <gtest/gtest.h>

#include <string>

#include "gust/closed_loop/trial.hpp"
#include "gust/core/config.hpp"

namespace gust::closed_loop {
namespace {

TrialResult fly_with(const FaultSpec& fault) {
  TrialSpec s;
  s.scenario_file = GUST_SOURCE_DIR "/config/scenarios/wind_corridor.yaml";
  s.config_dir = GUST_SOURCE_DIR "/config";
  s.zone_force = Eigen::Vector3d(0, 1.0, 0);
  s.seed = 1;
  s.trace_period_s = 0.0;
  s.fault = fault;
  return run_trial(s);
}

FaultSpec fault(FaultKind kind, double start_s, double duration_s = 1e9) {
  FaultSpec f;
  f.name = to_string(kind);
  f.kind = kind;
  f.start_s = start_s;
  f.duration_s = duration_s;
  return f;
}

class TransientFault : public ::testing::TestWithParam<FaultKind> {};

// Every one of these was flown as "valid" before: a second setpoint writer of zeros was
// obeyed (ground collision), a stray corridor replaced the real one
// (the NMPC then ran without constraints), 0-halfspace / 1e6-normal corridors were
// accepted, a stale pose became stage 0.
TEST_P(TransientFault, IsSurvivedAndTheGoalReached) {
  const TrialResult r = fly_with(fault(GetParam(), 2.0, 6.0));
  EXPECT_TRUE(r.success) << to_string(GetParam()) << ": " << r.summary_json;
  EXPECT_FALSE(r.collision);
  EXPECT_GT(r.min_clearance_m, 0.1) << r.summary_json;
  EXPECT_EQ(r.unconstrained_cycles, 0);
}

INSTANTIATE_TEST_SUITE_P(Campaign, TransientFault,
                         ::testing::Values(FaultKind::kRogueSetpoint, FaultKind::kStrayCorridor,
                                           FaultKind::kBadCorridor, FaultKind::kBadOdometry,
                                           FaultKind::kStaleOdometry, FaultKind::kForceOutlier),
                         [](const auto& info) { return std::string(to_string(info.param)); });

// A force of 1e6 m/s^2 marked valid for the rest of the flight: refused by the NMPC and the
// front-end (which holds); the vehicle never flies against it.
TEST(FaultCampaign, APersistentImplausibleForceHoldsWithoutACollision) {
  const TrialResult r = fly_with(fault(FaultKind::kForceOutlier, 3.0));
  EXPECT_FALSE(r.collision) << r.summary_json;
  EXPECT_GT(r.refused_forces, 100);
  EXPECT_GT(r.min_clearance_m, 0.1) << r.summary_json;
}

TEST(FaultPlan, LoadsStrictlyAndNamesTheProblem) {
  const auto plan = load_fault_plan_string(
      "faults:\n  - {name: a, kind: stale_odometry, start_s: 1, duration_s: 2}\n  - {name: b, kind: rogue_setpoint}\n",
      "plan.yaml");
  ASSERT_EQ(plan.size(), 2u);
  EXPECT_EQ(plan[0].kind, FaultKind::kStaleOdometry);
  EXPECT_DOUBLE_EQ(plan[0].duration_s, 2.0);
  EXPECT_EQ(plan[1].kind, FaultKind::kRogueSetpoint);
  EXPECT_DOUBLE_EQ(plan[1].start_s, 3.0);
  const auto error = [](const std::string& yaml) {
    try {
      load_fault_plan_string(yaml, "plan.yaml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("faults:\n  - {name: a, kind: lightning}\n").find("kind"), std::string::npos);
  EXPECT_NE(error("faults:\n  - {name: a, kind: bad_odometry, when: 3}\n").find("when"), std::string::npos);
  EXPECT_NE(error("faults:\n  - {name: a, kind: bad_odometry}\n  - {name: a, kind: stale_odometry}\n")
                .find("used twice"),
            std::string::npos);
  EXPECT_NE(error("faults: []\n").find("at least one fault"), std::string::npos);
  EXPECT_NO_THROW(load_fault_plan(GUST_SOURCE_DIR "/config/faults/campaign.yaml"));
}

}  // namespace
}  // namespace gust::closed_loop

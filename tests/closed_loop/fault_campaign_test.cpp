// Issue 20's fault campaign in lockstep: the whole stack flies wind_corridor while a
// hostile or broken peer publishes on its topics (closed_loop/fault_plan.hpp). No fault may
// fly the vehicle into an obstacle; faults that end must not keep it from the goal.
#include <gtest/gtest.h>

#include <string>
#include <vector>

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

// Network and process faults, through each component's ComponentBus: 10 % of every sensor
// topic lost for the whole flight, odometry 0.1 s late, each component frozen (as by
// SIGSTOP) or killed and started anew with its state lost. The rest of the stack holds
// or brakes inside the last valid corridor, and the flight finishes.
FaultSpec network_or_process(const std::string& yaml) {
  const auto plan = load_fault_plan_string("faults:\n  - " + yaml + "\n", "test");
  return plan.at(0);
}

class NetworkOrProcessFault : public ::testing::TestWithParam<const char*> {};

TEST_P(NetworkOrProcessFault, IsSurvivedAndTheGoalReached) {
  const FaultSpec f = network_or_process(GetParam());
  const TrialResult r = fly_with(f);
  EXPECT_TRUE(r.success) << f.name << ": " << r.summary_json;
  EXPECT_FALSE(r.collision);
  EXPECT_GT(r.min_clearance_m, 0.1) << r.summary_json;
  EXPECT_EQ(r.unconstrained_cycles, 0);
  if (f.kind == FaultKind::kLoss) {
    EXPECT_GT(r.lost_deliveries, 500) << "the loss never happened";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Campaign, NetworkOrProcessFault,
    ::testing::Values("{name: sensor_loss_10, kind: loss, topic: '*', probability: 0.1, start_s: 0}",
                      "{name: odometry_delay, kind: delay, topic: odometry, delay_s: 0.1, start_s: 2}",
                      "{name: freeze_force_estimator, kind: freeze, component: force_estimator, start_s: 4}",
                      "{name: freeze_mapping, kind: freeze, component: mapping, start_s: 4}",
                      "{name: freeze_frontend, kind: freeze, component: frontend, start_s: 4}",
                      "{name: freeze_corridor, kind: freeze, component: corridor, start_s: 4}",
                      "{name: freeze_nmpc, kind: freeze, component: nmpc, start_s: 4, duration_s: 1}",
                      "{name: restart_force_estimator, kind: restart, component: force_estimator, start_s: 4}",
                      "{name: restart_mapping, kind: restart, component: mapping, start_s: 4}",
                      "{name: restart_frontend, kind: restart, component: frontend, start_s: 4}",
                      "{name: restart_corridor, kind: restart, component: corridor, start_s: 4}",
                      "{name: restart_nmpc, kind: restart, component: nmpc, start_s: 4}"),
    [](const auto& info) {
      const std::string yaml = info.param;
      const size_t a = yaml.find("name: ") + 6;
      return yaml.substr(a, yaml.find(',', a) - a);
    });

// A frozen NMPC sends no setpoints: the vehicle side holds (SetpointGuard) and the flight
// resumes when it thaws; frozen long enough, the vehicle lands rather than drift.
TEST(FaultCampaign, ANmpcFrozenForLongLandsTheVehicleWithoutACollision) {
  const TrialResult r =
      fly_with(network_or_process("{name: f, kind: freeze, component: nmpc, start_s: 4, duration_s: 20}"));
  EXPECT_FALSE(r.collision) << r.summary_json;
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.summary_json.find("land"), std::string::npos) << r.summary_json;
}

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
  // Network and process faults: their own keys, and only theirs.
  const auto more = load_fault_plan_string(
      "faults:\n  - {name: l, kind: loss, probability: 0.2}\n  - {name: f, kind: freeze, component: nmpc}\n"
      "  - {name: r, kind: restart, component: corridor, start_s: 5}\n  - {name: d, kind: delay, topic: imu}\n",
      "plan.yaml");
  ASSERT_EQ(more.size(), 4u);
  EXPECT_EQ(more[0].topic, "*");
  EXPECT_DOUBLE_EQ(more[0].probability, 0.2);
  EXPECT_DOUBLE_EQ(more[1].duration_s, 2.0);
  EXPECT_EQ(more[2].component, "corridor");
  EXPECT_DOUBLE_EQ(more[2].duration_s, 0.5);
  EXPECT_DOUBLE_EQ(more[3].delay_s, 0.1);
  EXPECT_NE(error("faults:\n  - {name: a, kind: freeze, component: sim}\n").find("component"), std::string::npos);
  EXPECT_NE(error("faults:\n  - {name: a, kind: restart}\n").find("component"), std::string::npos);
  EXPECT_NE(error("faults:\n  - {name: a, kind: loss, probability: 1.5}\n").find("probability"), std::string::npos);
  EXPECT_NE(error("faults:\n  - {name: a, kind: delay, topic: '*'}\n").find("one topic"), std::string::npos);
  EXPECT_NE(error("faults:\n  - {name: a, kind: rogue_setpoint, component: nmpc}\n").find("freeze and restart"),
            std::string::npos);
  EXPECT_NE(error("faults:\n  - {name: a, kind: freeze, component: nmpc, topic: imu}\n").find("loss and delay"),
            std::string::npos);
  EXPECT_NO_THROW(load_fault_plan(GUST_SOURCE_DIR "/config/faults/campaign.yaml"));
  EXPECT_NO_THROW(load_fault_plan(GUST_SOURCE_DIR "/config/faults/sensor_loss.yaml"));
}

}  // namespace
}  // namespace gust::closed_loop

// The whole stack flies: sim + force estimator + mapping + front-end + corridor + NMPC on
// one LockstepBus, through the wind zone of wind_corridor to the goal.
#include <gtest/gtest.h>

#include <cmath>

#include "gust/closed_loop/trial.hpp"
#include "gust/core/config.hpp"

namespace gust::closed_loop {
namespace {

TrialSpec wind_corridor(Method m, const Eigen::Vector3d& force, uint64_t seed) {
  TrialSpec s;
  s.scenario_file = GUST_SOURCE_DIR "/config/scenarios/wind_corridor.yaml";
  s.config_dir = GUST_SOURCE_DIR "/config";
  s.method = m;
  s.zone_force = force;
  s.seed = seed;
  return s;
}

TEST(ClosedLoop, ProposedFliesThroughTheWindZoneToTheGoalDeterministically) {
  const TrialResult a = run_trial(wind_corridor(Method::kProposed, {0, 1.0, 0}, 1));
  EXPECT_TRUE(a.success) << a.summary_json;
  EXPECT_FALSE(a.collision) << a.summary_json;
  EXPECT_GT(a.min_clearance_m, 0.0) << a.summary_json;
  EXPECT_GT(a.traj_time_s, 9.0) << "18 m at <= 2 m/s";
  EXPECT_LT(a.traj_time_s, 40.0) << a.summary_json;
  EXPECT_FALSE(a.nmpc_ms.empty());
  const TrialResult b = run_trial(wind_corridor(Method::kProposed, {0, 1.0, 0}, 1));
  EXPECT_EQ(a.summary_json, b.summary_json) << "same seed, same flight";
  EXPECT_EQ(a.replans, b.replans);
}

// Determinism whatever ran before (issue 18): trials of other scenarios, methods and
// seeds on the same thread leave nothing behind that changes the next flight, to the
// last bit of its trace.
TEST(ClosedLoop, ATrialFliesTheSameWhateverRanBeforeItOnTheSameThread) {
  const TrialSpec target = wind_corridor(Method::kProposed, {0, 1.5, 0}, 3);
  const TrialResult alone = run_trial(target);
  TrialSpec tracking;
  tracking.scenario_file = GUST_SOURCE_DIR "/config/scenarios/tracking_ellipse.yaml";
  tracking.config_dir = GUST_SOURCE_DIR "/config";
  tracking.zone_force = Eigen::Vector3d(0, 2.5, 0);
  EXPECT_TRUE(run_trial(tracking).success);
  EXPECT_TRUE(run_trial(wind_corridor(Method::kUnawareObserver, {0, 2.0, 0}, 2)).success);
  const TrialResult after = run_trial(target);
  EXPECT_EQ(alone.summary_json, after.summary_json);
  ASSERT_EQ(alone.trace.size(), after.trace.size());
  for (size_t i = 0; i < alone.trace.size(); ++i) {
    const TraceSample &a = alone.trace[i], &b = after.trace[i];
    ASSERT_EQ(a.t_s, b.t_s) << i;
    ASSERT_EQ(a.position, b.position) << "t " << a.t_s;
    ASSERT_EQ(a.velocity, b.velocity) << "t " << a.t_s;
    ASSERT_EQ(a.a_cmd, b.a_cmd) << "t " << a.t_s;
    ASSERT_EQ(a.force_est, b.force_est) << "t " << a.t_s;
  }
  EXPECT_EQ(alone.replans, after.replans);
}

// The paper's point: pushed by 2 m/s^2 toward the corridor walls, the force-aware stack
// keeps a wider margin than the same stack ignoring the force (deterministic: seed 1).
TEST(ClosedLoop, ForceAwarenessKeepsMoreClearanceThanTheUnawareBaseline) {
  const TrialResult aware = run_trial(wind_corridor(Method::kProposed, {0, 2.0, 0}, 1));
  const TrialResult unaware = run_trial(wind_corridor(Method::kUnaware, {0, 2.0, 0}, 1));
  EXPECT_TRUE(aware.success) << aware.summary_json;
  EXPECT_GT(aware.min_clearance_m, unaware.min_clearance_m + 0.1)
      << "aware " << aware.summary_json << "\nunaware " << unaware.summary_json;
}

// Table I's mission: the known elliptical reference handed to corridor + NMPC, through
// the 1.5 m/s^2 zone between the walls flanking the path.
TEST(ClosedLoop, TrackingMissionFliesTheEllipseBetweenTheWalls) {
  TrialSpec s;
  s.scenario_file = GUST_SOURCE_DIR "/config/scenarios/tracking_ellipse.yaml";
  s.config_dir = GUST_SOURCE_DIR "/config";
  s.zone_force = Eigen::Vector3d(0, 1.5, 0);
  const TrialResult r = run_trial(s);
  EXPECT_TRUE(r.success) << r.summary_json;
  EXPECT_FALSE(r.collision) << r.summary_json;
  EXPECT_EQ(r.replans, 0) << "no front-end in the tracking mission";
  // One lap of 15.8 s of motion; arrival within the goal tolerance of the end point.
  EXPECT_GT(r.traj_time_s, 13.0) << r.summary_json;
  EXPECT_LT(r.traj_time_s, 17.5) << r.summary_json;
  EXPECT_GT(r.max_path_error_m, 0.0);
  EXPECT_LT(r.max_path_error_m, 0.8) << "the walls stand 1.0 m off the path";
  // 10 Hz trace over the 18 s run, with the wind seen and estimated inside the zone.
  ASSERT_GE(r.trace.size(), 170u);
  bool estimated = false;
  for (const TraceSample& q : r.trace)
    if (q.force_true.y() > 1.4 && std::abs(q.force_est.y() - q.force_true.y()) < 0.2) estimated = true;
  EXPECT_TRUE(estimated);
  // The paper's window (issue 22): the reference's 15.8 s of motion, a cost no lower than
  // flying the reference exactly takes and no higher than the whole run's, the RMS error
  // below the worst; the trace carries the reference.
  EXPECT_NEAR(r.window_s, 15.8, 0.02);
  EXPECT_GT(r.window_ideal_cost, 20.0) << "1.5 m/s^2 held for about 7 s of the lap, and the turns";
  EXPECT_GE(r.window_control_cost, 0.95 * r.window_ideal_cost);
  EXPECT_LT(r.window_control_cost, r.control_cost);
  EXPECT_GT(r.rms_path_error_m, 0.0);
  EXPECT_LT(r.rms_path_error_m, r.max_path_error_m);
  EXPECT_NEAR((r.trace.front().reference - Eigen::Vector3d(4, 0, 1.5)).norm(), 0.0, 1e-9) << "the start point";
}

TEST(ClosedLoop, BadSpecsFailClearly) {
  TrialSpec s = wind_corridor(Method::kProposed, {0, 1, 0}, 1);
  s.zone_name = "no_such_zone";
  try {
    run_trial(s);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no force zone named 'no_such_zone'"), std::string::npos) << e.what();
  }
  s = wind_corridor(Method::kProposed, {0, 1, 0}, 1);
  s.scenario_file = GUST_SOURCE_DIR "/config/scenarios/hover.yaml";  // no goal, no reference
  s.zone_force.reset();
  try {
    run_trial(s);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("needs at least one goal or a reference"), std::string::npos) << e.what();
  }
  EXPECT_EQ(parse_method("unaware+observer"), Method::kUnawareObserver);
  EXPECT_EQ(parse_method("fast"), std::nullopt);
}

}  // namespace
}  // namespace gust::closed_loop

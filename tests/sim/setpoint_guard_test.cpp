// SetpointGuard: every rejection reason, the failsafe timing (hold, then land), resume,
// the config rules and the default geofence.
#include "gust/sim/setpoint_guard.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace gust::sim {
namespace {

const Box kFence{{-5, -5, 0.3}, {5, 5, 4}};

SetpointCandidate good(TimeNs stamp) {
  SetpointCandidate c;
  c.source_id = "nmpc";
  c.stamp = stamp;
  c.position = {0, 0, 1.2};
  c.velocity = {0.5, 0, 0};
  c.acceleration = {0.2, 0, 0};
  c.yaw_rate = 0.1;
  c.attitude_valid = true;
  c.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()));
  c.thrust = 9.81;
  return c;
}

VehicleState at(const Eigen::Vector3d& p) { return VehicleState{p, Eigen::Vector3d::Zero()}; }

TEST(SetpointGuard, AcceptsAPlausibleStreamAndStartsTracking) {
  SetpointGuard g(SetpointGuardConfig{}, kFence);
  EXPECT_EQ(g.state(), FailsafeState::kWaiting);
  const auto v = g.check(good(from_sec(1.0)), from_sec(1.0), at({0, 0, 1.2}));
  ASSERT_TRUE(v.accepted) << v.detail;
  ASSERT_TRUE(v.transition.has_value());
  EXPECT_EQ(v.transition->from, FailsafeState::kWaiting);
  EXPECT_EQ(v.transition->to, FailsafeState::kTracking);
  EXPECT_EQ(v.transition->at, from_sec(1.0));
  EXPECT_EQ(v.transition->reason, "first accepted setpoint from 'nmpc': tracking");
  // The next one changes no state.
  const auto w = g.check(good(from_sec(1.01)), from_sec(1.01), at({0, 0, 1.2}));
  EXPECT_TRUE(w.accepted);
  EXPECT_FALSE(w.transition.has_value());
  EXPECT_EQ(g.accepted(), 2u);
  EXPECT_EQ(g.rejected_total(), 0u);
}

struct Case {
  const char* name;
  RejectReason reason;
  void (*mutate)(SetpointCandidate*);
  const char* detail;  // a part of the detail text
};

TEST(SetpointGuard, RejectsEachImplausibleSetpointWithItsReason) {
  const TimeNs now = from_sec(2.0);
  const std::vector<Case> cases{
      {"rogue source", RejectReason::kWrongSource, [](SetpointCandidate* c) { c->source_id = "rogue"; },
       "source_id 'rogue', accepted 'nmpc'"},
      {"empty source", RejectReason::kWrongSource, [](SetpointCandidate* c) { c->source_id.clear(); },
       "source_id ''"},
      {"NaN position", RejectReason::kNonFinite, [](SetpointCandidate* c) { c->position.x() = std::nan(""); },
       "NaN"},
      {"inf yaw rate", RejectReason::kNonFinite, [](SetpointCandidate* c) { c->yaw_rate = INFINITY; }, "NaN"},
      {"NaN thrust", RejectReason::kNonFinite, [](SetpointCandidate* c) { c->thrust = std::nan(""); }, "NaN"},
      {"future stamp", RejectReason::kFutureStamp, [](SetpointCandidate* c) { c->stamp += from_sec(0.5); },
       "0.5 s ahead of now > 0.1"},
      {"stale stamp", RejectReason::kStaleStamp, [](SetpointCandidate* c) { c->stamp -= from_sec(1.0); },
       "1 s old > 0.3"},
      {"zero stamp (rogue zeros)", RejectReason::kStaleStamp, [](SetpointCandidate* c) { c->stamp = 0; },
       "2 s old"},
      {"below the fence", RejectReason::kOutsideGeofence, [](SetpointCandidate* c) { c->position.z() = 0.0; },
       "position [0, 0, 0] outside [-5, -5, 0.3] .. [5, 5, 4]"},
      {"beyond the fence", RejectReason::kOutsideGeofence, [](SetpointCandidate* c) { c->position.x() = 6; },
       "outside"},
      {"far from the vehicle", RejectReason::kFarFromVehicle, [](SetpointCandidate* c) { c->position.x() = 3.5; },
       "3.5 m from the vehicle > 3"},
      {"too fast", RejectReason::kSpeed, [](SetpointCandidate* c) { c->velocity = {0, 9, 0}; }, "|v| = 9 m/s > 8"},
      {"too hard", RejectReason::kAcceleration, [](SetpointCandidate* c) { c->acceleration = {0, 0, 25}; },
       "|a| = 25 m/s^2 > 20"},
      {"yaw spin", RejectReason::kYawRate, [](SetpointCandidate* c) { c->yaw_rate = -4; }, "|yaw_rate| = 4 rad/s > 3"},
      {"free fall", RejectReason::kTilt, [](SetpointCandidate* c) { c->acceleration = {0, 0, -12}; }, "tilt of 180"},
      {"steep thrust", RejectReason::kTilt, [](SetpointCandidate* c) { c->acceleration = {19, 0, -5}; }, "> 75"},
      {"steep attitude", RejectReason::kTilt,
       [](SetpointCandidate* c) { c->attitude = Eigen::Quaterniond(Eigen::AngleAxisd(1.5, Eigen::Vector3d::UnitX())); },
       "attitude tilt"},
      {"thrust", RejectReason::kThrust, [](SetpointCandidate* c) { c->thrust = 35; },
       "thrust 35 m/s^2 outside [0, 30]"},
  };
  for (const auto& k : cases) {
    SetpointGuard g(SetpointGuardConfig{}, kFence);
    SetpointCandidate c = good(now);
    k.mutate(&c);
    const auto v = g.check(c, now, at({0, 0, 1.2}));
    EXPECT_FALSE(v.accepted) << k.name;
    ASSERT_TRUE(v.reason.has_value()) << k.name;
    EXPECT_EQ(*v.reason, k.reason) << k.name << ": " << to_string(*v.reason) << " " << v.detail;
    EXPECT_NE(v.detail.find(k.detail), std::string::npos) << k.name << ": " << v.detail;
    EXPECT_EQ(g.rejected(k.reason), 1u) << k.name;
    EXPECT_EQ(g.rejected_total(), 1u) << k.name;
    EXPECT_EQ(g.state(), FailsafeState::kWaiting) << k.name << ": a rejected sample changes no state";
    EXPECT_FALSE(v.transition.has_value());
  }
  // Attitude and thrust fields are only checked when valid.
  SetpointGuard g(SetpointGuardConfig{}, kFence);
  SetpointCandidate c = good(now);
  c.attitude_valid = false;
  c.thrust = 100;
  c.attitude = Eigen::Quaterniond(0, 0, 0, 0);
  EXPECT_TRUE(g.check(c, now, at({0, 0, 1.2})).accepted);
}

TEST(SetpointGuard, PositionJumpCountsFromThePreviousAcceptedSetpointWhileTracking) {
  SetpointGuard g(SetpointGuardConfig{}, kFence);
  ASSERT_TRUE(g.check(good(0), 0, at({0, 0, 1.2})).accepted);
  SetpointCandidate c = good(from_sec(0.01));
  c.position = {1.5, 0, 1.2};  // 1.5 m from the last one, 1.5 m from the vehicle
  const auto v = g.check(c, from_sec(0.01), at({0, 0, 1.2}));
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.reason, RejectReason::kPositionJump);
  EXPECT_EQ(v.detail, "1.5 m from the previous setpoint > 1");
  // Holding, the vehicle is the only reference: the same setpoint resumes tracking.
  g.update(from_sec(1.0));
  ASSERT_EQ(g.state(), FailsafeState::kHold);
  c.stamp = from_sec(1.0);
  const auto w = g.check(c, from_sec(1.0), at({0, 0, 1.2}));
  EXPECT_TRUE(w.accepted) << w.detail;
}

TEST(SetpointGuard, LossHoldsThenLandsAtTheConfiguredTimesAndAStreamResumes) {
  SetpointGuardConfig cfg;
  cfg.setpoint_timeout_s = 0.5;
  cfg.land_timeout_s = 5.0;
  SetpointGuard g(cfg, kFence);
  // No timeout before the first setpoint: the vehicle holds its start.
  EXPECT_TRUE(g.update(from_sec(100)).empty());
  EXPECT_EQ(g.state(), FailsafeState::kWaiting);
  const TimeNs t0 = from_sec(100);
  for (int i = 0; i <= 100; ++i) {
    const TimeNs t = t0 + i * 10 * kNsPerMs;
    ASSERT_TRUE(g.check(good(t), t, at({0, 0, 1.2})).accepted);
    EXPECT_TRUE(g.update(t).empty());
  }
  const TimeNs last = t0 + from_sec(1.0);
  EXPECT_TRUE(g.update(last + from_sec(0.499)).empty());
  // Rejected samples do not keep the stream alive.
  SetpointCandidate rogue = good(last + from_sec(0.3));
  rogue.source_id = "rogue";
  EXPECT_FALSE(g.check(rogue, last + from_sec(0.3), at({0, 0, 1.2})).accepted);
  auto hold = g.update(last + from_sec(0.6));
  ASSERT_EQ(hold.size(), 1u);
  EXPECT_EQ(hold[0].from, FailsafeState::kTracking);
  EXPECT_EQ(hold[0].to, FailsafeState::kHold);
  EXPECT_EQ(hold[0].at, last + from_sec(0.5));  // exact, though observed late
  EXPECT_EQ(hold[0].reason, "no accepted setpoint for 0.5 s: holding");
  EXPECT_EQ(g.state_since(), last + from_sec(0.5));
  EXPECT_TRUE(g.update(last + from_sec(5.49)).empty());
  auto land = g.update(last + from_sec(5.5));
  ASSERT_EQ(land.size(), 1u);
  EXPECT_EQ(land[0].from, FailsafeState::kHold);
  EXPECT_EQ(land[0].to, FailsafeState::kLand);
  EXPECT_EQ(land[0].at, last + from_sec(5.5));
  EXPECT_EQ(land[0].reason, "no accepted setpoint for 5 s in hold: landing");
  // The stream returns while landing: tracking again.
  const TimeNs back = last + from_sec(7.0);
  const auto v = g.check(good(back), back, at({0, 0, 0.8}));
  ASSERT_TRUE(v.accepted);
  ASSERT_TRUE(v.transition.has_value());
  EXPECT_EQ(v.transition->from, FailsafeState::kLand);
  EXPECT_EQ(v.transition->to, FailsafeState::kTracking);
  EXPECT_EQ(v.transition->reason, "accepted setpoints again from 'nmpc': tracking");
  // Both timeouts at once when observed very late; then touchdown is final.
  auto both = g.update(back + from_sec(60));
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[0].at, back + from_sec(0.5));
  EXPECT_EQ(both[1].at, back + from_sec(5.5));
  const auto down = g.touched_down(back + from_sec(61));
  ASSERT_TRUE(down.has_value());
  EXPECT_EQ(down->to, FailsafeState::kLanded);
  EXPECT_FALSE(g.touched_down(back + from_sec(62)).has_value());
  const TimeNs late = back + from_sec(62);
  const auto after = g.check(good(late), late, at({0, 0, 0.13}));
  EXPECT_FALSE(after.accepted);
  EXPECT_EQ(after.reason, RejectReason::kLanded);
}

TEST(SetpointGuard, ConfigIsLoadedStrictlyAndValidatedWithTheFieldValueAndRule) {
  const auto c = SetpointGuardConfig::load(ConfigNode::load_string(
      "{accepted_source: mpc2, setpoint_timeout_s: 0.3, land_timeout_s: 2, geofence: {min: [0, 0, 0.5], max: [9, 9, "
      "3]}}",
      "<guard>"));
  EXPECT_EQ(c.accepted_source, "mpc2");
  EXPECT_EQ(c.setpoint_timeout_s, 0.3);
  EXPECT_EQ(c.land_timeout_s, 2.0);
  ASSERT_TRUE(c.geofence.has_value());
  EXPECT_EQ(c.geofence->max, Eigen::Vector3d(9, 9, 3));
  const std::vector<std::pair<std::string, std::string>> bad{
      {"{setpoint_timeout_s: 0}", "key 'setpoint_timeout_s': 0 must be in (0, 10]"},
      {"{land_timeout_s: -1}", "key 'land_timeout_s': -1 must be in (0, 600]"},
      {"{accepted_source: ''}", "key 'accepted_source'"},
      {"{max_tilt_deg: 90}", "key 'max_tilt_deg': 90 must be in (0, 90)"},
      {"{min_thrust_mps2: 5, max_thrust_mps2: 4}", "key 'max_thrust_mps2': 4 must be > min_thrust_mps2 (5)"},
      {"{geofence: {min: [0, 0, 1], max: [1, 1, 1]}}", "key 'geofence.max': [1, 1, 1] must be > geofence.min"},
      {"{geofence: {min: [0, 0, 1]}}", "geofence.max"},
  };
  for (const auto& [yaml, expected] : bad) {
    try {
      SetpointGuardConfig::load(ConfigNode::load_string(yaml, "<guard>"));
      ADD_FAILURE() << yaml << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << yaml << " -> " << e.what();
    }
  }
  // Unknown keys: the caller's finish() names them.
  auto root = ConfigNode::load_string("{max_sped_mps: 3}", "<guard>");
  SetpointGuardConfig::load(root);
  EXPECT_THROW(root.finish(), ConfigError);
}

TEST(SetpointGuard, DefaultGeofenceIsTheWorldShrunkByTheMarginAboveTheGround) {
  SetpointGuardConfig cfg;
  const Box b = resolve_geofence(cfg, {-3, -6, -1}, {22, 6, 4}, true);
  EXPECT_TRUE(b.min.isApprox(Eigen::Vector3d(-2.7, -5.7, 0.3)));
  EXPECT_TRUE(b.max.isApprox(Eigen::Vector3d(21.7, 5.7, 3.7)));
  const Box no_ground = resolve_geofence(cfg, {-3, -6, -1}, {22, 6, 4}, false);
  EXPECT_NEAR(no_ground.min.z(), -0.7, 1e-12);
  cfg.geofence = Box{{0, 0, 1}, {2, 2, 2}};
  EXPECT_EQ(resolve_geofence(cfg, {-3, -6, -1}, {22, 6, 4}, true).min, Eigen::Vector3d(0, 0, 1));
  cfg.geofence.reset();
  cfg.geofence_margin_m = 3;
  try {
    resolve_geofence(cfg, {-1, -1, -1}, {1, 1, 4}, true);
    ADD_FAILURE() << "no room left";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("setpoint_guard.geofence_margin_m = 3 leaves no room"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(SetpointGuard(SetpointGuardConfig{}, Box{{0, 0, 0}, {0, 1, 1}}), std::invalid_argument);
}

}  // namespace
}  // namespace gust::sim

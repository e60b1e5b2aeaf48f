// ForceEstimatorComponent on a LockstepBus with the simulator (SimComponent): the
// published external_force against ground_truth, odometry rate and accuracy, bad input
// messages, determinism, configuration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "gust/core/lockstep_bus.hpp"
#include "gust/force_estimator/force_estimator_component.hpp"
#include "gust/sim/sim_component.hpp"

namespace gust::force_estimator {
namespace {

sim::Scenario scenario(const std::string& file) {
  sim::Scenario s = sim::load_scenario_file(GUST_SOURCE_DIR "/config/scenarios/" + file);
  s.sensors.depth.enabled = false;  // not an input of the estimator; ray casting is slow
  return s;
}

// The shipped file with the scenario's vehicle.
ForceEstimatorComponentConfig config_for(const sim::Scenario& s) {
  ConfigNode root = ConfigNode::load_file(GUST_SOURCE_DIR "/config/force_estimator.yaml");
  ForceEstimatorComponentConfig c = ForceEstimatorComponentConfig::load(root);
  root.finish();
  c.estimator.mass_kg = s.vehicle.mass_kg;
  c.estimator.thrust_coefficient = s.vehicle.thrust_coefficient;
  c.estimator.drag_coefficient = s.vehicle.drag_coefficient;
  // No wall-time cap: runs on a loaded machine must stay bit-identical (the iteration
  // cap still bounds every solve).
  c.estimator.max_solve_time_s = 10.0;
  return c;
}

struct RunRecord {
  std::vector<msg::ExternalForce> forces;
  std::vector<msg::Odometry> odometry;
  std::map<TimeNs, msg::GroundTruth> truth;
  InputRejects rejects;
  DropCounters drops;
  uint64_t dropped_total = 0;
  int injected = 0;  // bad samples per kind
};

// Runs sim + estimator for duration_s (flying the scenario's reference); with `inject`, every 37 ms a NaN imu, a 3-entry
// rotor_speeds, a NaN pose and a duplicate of the last imu sample go out on the same topics.
RunRecord run_stack(const sim::Scenario& s, double duration_s, bool inject = false,
        const std::optional<ForceEstimatorComponentConfig>& config = {}) {
  LockstepBus bus;
  sim::SimComponent sim(bus, s, sim::SimComponentConfig{});
  ForceEstimatorComponent fe(bus, config ? *config : config_for(s));
  RunRecord r;
  bus.subscribe<msg::ExternalForce>("external_force", [&](const msg::ExternalForce& m) { r.forces.push_back(m); });
  bus.subscribe<msg::Odometry>("odometry", [&](const msg::Odometry& m) { r.odometry.push_back(m); });
  bus.subscribe<msg::GroundTruth>("ground_truth",
                                  [&](const msg::GroundTruth& m) { r.truth[m.header().stamp_ns()] = m; });
  msg::Imu last_imu;
  bool have_imu = false;
  bus.subscribe<msg::Imu>("imu", [&](const msg::Imu& m) {
    // The simulator's samples only (this subscription also sees the injected ones).
    if (!std::isfinite(m.linear_acceleration().y()) || (have_imu && m.header().stamp_ns() <= last_imu.header().stamp_ns()))
      return;
    last_imu = m;
    have_imu = true;
  });
  auto imu_pub = bus.advertise<msg::Imu>("imu");
  auto rotor_pub = bus.advertise<msg::RotorSpeeds>("rotor_speeds");
  auto pose_pub = bus.advertise<msg::PoseMeasurement>("pose_measurement");
  // The scenario's reference (if any) flown as trajectory_setpoint at 100 Hz, as the
  // NMPC would: the simulator only holds the start pose otherwise.
  auto sp_pub = bus.advertise<msg::TrajectorySetpoint>("trajectory_setpoint");
  if (s.reference) {
    bus.timer(10 * kNsPerMs, [&] {
      const sim::Setpoint sp = sim::ellipse_setpoint(*s.reference, bus.now() - sim.epoch());
      msg::TrajectorySetpoint m;
      m.header(msgs::make_header(bus.now(), 0, "world"));
      m.position(msgs::to_msg(sp.position));
      m.velocity(msgs::to_msg(sp.velocity));
      m.acceleration(msgs::to_msg(sp.acceleration));
      m.yaw(sp.yaw);
      m.yaw_rate(sp.yaw_rate);
      m.source_id(msgs::kNmpcSetpointSource);  // the sim flies the accepted source only
      sp_pub.publish(m);
    });
  }
  if (inject) {
    bus.timer(37 * kNsPerMs, [&] {
      if (!have_imu) return;
      msg::Imu bad = last_imu;
      bad.header().stamp_ns(bus.now() + 1);
      bad.linear_acceleration().y(std::nan(""));
      imu_pub.publish(bad);
      imu_pub.publish(last_imu);  // duplicate stamp
      msg::RotorSpeeds rs;
      rs.header(msgs::make_header(bus.now() + 1, 0, "body"));
      rs.speeds() = {500.0, 500.0, 500.0};
      rotor_pub.publish(rs);
      msg::PoseMeasurement p;
      p.header(msgs::make_header(bus.now() + 1, 0, "world"));
      p.position().x(std::nan(""));
      p.orientation().w(1.0);
      pose_pub.publish(p);
      ++r.injected;
    });
  }
  bus.run_until(from_sec(duration_s));
  r.rejects = fe.input_rejects();
  r.drops = fe.estimator().drops();
  r.dropped_total = fe.dropped_total();
  EXPECT_EQ(fe.published_forces(), r.forces.size());
  EXPECT_EQ(fe.published_odometry(), r.odometry.size());
  return r;
}

Eigen::Vector3d truth_force(const RunRecord& r, TimeNs t) {
  auto it = r.truth.lower_bound(t);
  if (it == r.truth.end()) --it;
  return msgs::to_eigen(it->second.external_force());
}

// Errors of the valid forces from t0 on against the truth; samples whose truth changed
// by more than 0.05 m/s^2 within `settle_s` before them are skipped (transients).
struct ForceErrors {
  Eigen::Vector3d rmse = Eigen::Vector3d::Zero();
  double max_abs = 0.0;
  double first_valid_s = -1.0;
  int samples = 0;
  int invalid_after_t0 = 0;
};
ForceErrors force_errors(const RunRecord& r, double t0, double settle_s = 0.6) {
  ForceErrors e;
  Eigen::Vector3d sq = Eigen::Vector3d::Zero();
  for (const auto& f : r.forces) {
    const TimeNs t = f.header().stamp_ns();
    if (f.valid() && e.first_valid_s < 0) e.first_valid_s = to_sec(t);
    if (to_sec(t) < t0) continue;
    if (!f.valid()) {
      ++e.invalid_after_t0;
      continue;
    }
    const Eigen::Vector3d truth = truth_force(r, t);
    if ((truth - truth_force(r, t - from_sec(settle_s))).norm() > 0.05) continue;
    const Eigen::Vector3d err = msgs::to_eigen(f.force()) - truth;
    sq += err.cwiseAbs2();
    e.max_abs = std::max(e.max_abs, err.cwiseAbs().maxCoeff());
    ++e.samples;
  }
  if (e.samples > 0) e.rmse = (sq / e.samples).cwiseSqrt();
  return e;
}

std::vector<double> force_trace(const RunRecord& r) {
  std::vector<double> t;
  for (const auto& f : r.forces) {
    t.push_back(static_cast<double>(f.header().stamp_ns()));
    for (const auto& v : {f.force(), f.sigma(), f.accel_bias()}) {
      t.push_back(v.x());
      t.push_back(v.y());
      t.push_back(v.z());
    }
    t.push_back(static_cast<double>(f.status()));
    t.push_back(f.valid() ? 1.0 : 0.0);
  }
  return t;
}

TEST(ForceEstimatorComponent, PayloadForceConvergesToTheGroundTruth) {
  const sim::Scenario s = scenario("payload.yaml");
  const RunRecord r = run_stack(s, 8.0);
  // One estimate per pose (20 Hz) from the first pose on.
  EXPECT_NEAR(static_cast<double>(r.forces.size()), 160, 3);
  for (size_t i = 1; i < r.forces.size(); ++i)
    ASSERT_EQ(r.forces[i].header().stamp_ns() - r.forces[i - 1].header().stamp_ns(), 50 * kNsPerMs) << i;
  const Eigen::Vector3d truth = truth_force(r, from_sec(5.0));
  EXPECT_NEAR(truth.z(), -1.65, 0.02) << "the payload scenario's equivalent force";
  const ForceErrors e = force_errors(r, 2.0);
  std::printf("payload hover: first valid %.2f s, rmse (%.4f %.4f %.4f), max %.4f m/s^2 over %d keyframes\n",
              e.first_valid_s, e.rmse.x(), e.rmse.y(), e.rmse.z(), e.max_abs, e.samples);
  EXPECT_GT(e.first_valid_s, 0.0);
  EXPECT_LT(e.first_valid_s, 1.0);  // measured 0.45 s: the 10 initialising keyframes
  EXPECT_EQ(e.invalid_after_t0, 0);
  EXPECT_GE(e.samples, 115);
  // Measured: RMSE (0.020, 0.017, 0.012), max 0.059 m/s^2.
  EXPECT_LT(e.rmse.maxCoeff(), 0.04);
  EXPECT_LT(e.max_abs, 0.10);
  const auto& last = r.forces.back();
  EXPECT_TRUE(last.valid());
  EXPECT_EQ(last.status(), msg::ESTIMATE_OK);
  EXPECT_EQ(last.window_size(), 10u);
  EXPECT_EQ(last.header().frame_id(), "world");
  EXPECT_GT(last.sigma().z(), 0.0);
  EXPECT_LT(last.sigma().z(), 0.5);
  EXPECT_EQ(r.dropped_total, 0u);
  // Update time per keyframe, for the record (never asserted).
  std::vector<double> ms;
  for (const auto& f : r.forces) ms.push_back(f.solve_ms());
  std::sort(ms.begin(), ms.end());
  std::printf("keyframe update: median %.2f ms, max %.2f ms\n", ms[ms.size() / 2], ms.back());
}

TEST(ForceEstimatorComponent, TracksTheWindOnAMovingVehicleWithImuRateOdometry) {
  // Ellipse at 1.5 m/s in and out of a (0, 1.5, 0) m/s^2 wind zone, yawing along the path.
  const sim::Scenario s = scenario("tracking_ellipse.yaml");
  const RunRecord r = run_stack(s, 12.0);
  const ForceErrors e = force_errors(r, 2.0);
  std::printf("ellipse + wind: first valid %.2f s, rmse (%.4f %.4f %.4f), max %.4f m/s^2 over %d keyframes\n",
              e.first_valid_s, e.rmse.x(), e.rmse.y(), e.rmse.z(), e.max_abs, e.samples);
  EXPECT_EQ(e.invalid_after_t0, 0);
  EXPECT_GE(e.samples, 100);
  // Measured: RMSE (0.015, 0.015, 0.016), max 0.065 m/s^2 (outside 0.6 s after the zone border).
  EXPECT_LT(e.rmse.maxCoeff(), 0.04);
  EXPECT_LT(e.max_abs, 0.15);
  // The run crosses the zone border: both forces seen and estimated.
  bool saw_wind = false, saw_calm = false;
  for (const auto& f : r.forces) {
    if (!f.valid()) continue;
    const double y = truth_force(r, f.header().stamp_ns()).y();
    saw_wind |= y > 1.4 && f.force().y() > 1.2;
    saw_calm |= y < 0.1 && std::abs(f.force().y()) < 0.3;
  }
  EXPECT_TRUE(saw_wind);
  EXPECT_TRUE(saw_calm);
  // Leaving the zone: from the first truth sample off the wind to the estimate within
  // 0.2 m/s^2 of the truth on every axis for good.
  TimeNs exit = -1;
  for (const auto& [t, g] : r.truth)
    if (t > from_sec(2.0) && g.external_force().y() < 1.49) {
      exit = t;
      break;
    }
  ASSERT_GT(exit, 0) << "the vehicle left the wind zone";
  TimeNs settled = -1;
  for (const auto& f : r.forces) {
    const TimeNs t = f.header().stamp_ns();
    if (t < exit) continue;
    const bool close = f.valid() && (msgs::to_eigen(f.force()) - truth_force(r, t)).cwiseAbs().maxCoeff() < 0.2;
    if (!close) settled = -1;
    else if (settled < 0) settled = t;
  }
  ASSERT_GT(settled, 0);
  const double settle_ms = to_sec(settled - exit) * 1e3;
  std::printf("zone exit at %.2f s: settled within 0.2 m/s^2 after %.0f ms\n", to_sec(exit), settle_ms);
  EXPECT_LT(settle_ms, 300.0);  // measured 80 ms

  // Odometry: every IMU sample (2.5 ms) after initialisation, close to the truth.
  ASSERT_GT(r.odometry.size(), 100u);
  const double span = to_sec(r.odometry.back().header().stamp_ns() - r.odometry.front().header().stamp_ns());
  const double rate = (r.odometry.size() - 1) / span;
  EXPECT_NEAR(rate, 400.0, 1.0);
  for (size_t i = 1; i < r.odometry.size(); ++i)
    ASSERT_EQ(r.odometry[i].header().stamp_ns() - r.odometry[i - 1].header().stamp_ns(), 2'500'000) << i;
  double sq_p = 0, sq_v = 0, max_p = 0, sq_att = 0;
  int n = 0;
  for (const auto& o : r.odometry) {
    const TimeNs t = o.header().stamp_ns();
    if (to_sec(t) < 1.0) continue;
    const auto it = r.truth.find(t);
    if (it == r.truth.end()) continue;
    const double ep = (msgs::to_eigen(o.position()) - msgs::to_eigen(it->second.position())).norm();
    const double ev = (msgs::to_eigen(o.velocity()) - msgs::to_eigen(it->second.velocity())).norm();
    const double ea =
        msgs::to_eigen(o.orientation()).angularDistance(msgs::to_eigen(it->second.orientation()));
    sq_p += ep * ep;
    sq_v += ev * ev;
    sq_att += ea * ea;
    max_p = std::max(max_p, ep);
    ++n;
  }
  ASSERT_GT(n, 900);
  const double rmse_p = std::sqrt(sq_p / n), rmse_v = std::sqrt(sq_v / n), rmse_att = std::sqrt(sq_att / n);
  std::printf("odometry: %.1f Hz, position rmse %.4f m (max %.4f), velocity rmse %.4f m/s, attitude rmse %.5f rad\n",
              rate, rmse_p, max_p, rmse_v, rmse_att);
  // Measured: 7.8 mm (max 21 mm), 0.020 m/s, 0.0020 rad.
  EXPECT_LT(rmse_p, 0.015);
  EXPECT_LT(max_p, 0.04);
  EXPECT_LT(rmse_v, 0.035);
  EXPECT_LT(rmse_att, 0.005);
  const auto& last = r.odometry.back();
  EXPECT_EQ(last.status(), msg::ESTIMATE_OK);
  EXPECT_GT(last.position_sigma().x(), 0.0);
  EXPECT_LT(last.position_sigma().x(), 0.05);
}

TEST(ForceEstimatorComponent, SameInputsGiveIdenticalForceSequences) {
  const sim::Scenario s = scenario("payload.yaml");
  const auto a = force_trace(run_stack(s, 4.0));
  const auto b = force_trace(run_stack(s, 4.0));
  ASSERT_GT(a.size(), 70u * 13u);
  EXPECT_EQ(a, b);
}

TEST(ForceEstimatorComponent, BadMessagesAreDroppedAndCountedWithoutTouchingTheEstimate) {
  const sim::Scenario s = scenario("payload.yaml");
  const RunRecord clean = run_stack(s, 4.0);
  const RunRecord dirty = run_stack(s, 4.0, /*inject=*/true);
  ASSERT_GT(dirty.injected, 100);
  const uint64_t n = static_cast<uint64_t>(dirty.injected);
  EXPECT_EQ(dirty.rejects.rotor_speeds_wrong_size, n);
  EXPECT_EQ(static_cast<uint64_t>(dirty.drops.imu_nonfinite), n);
  EXPECT_EQ(static_cast<uint64_t>(dirty.drops.imu_duplicate), n);
  EXPECT_EQ(static_cast<uint64_t>(dirty.drops.pose_invalid), n);
  EXPECT_EQ(dirty.dropped_total, 4 * n);
  EXPECT_EQ(clean.dropped_total, 0u);
  // Bit-identical estimates and the same odometry samples: nothing bad reached the window.
  EXPECT_EQ(force_trace(dirty), force_trace(clean));
  ASSERT_EQ(dirty.odometry.size(), clean.odometry.size());
  for (size_t i = 0; i < clean.odometry.size(); ++i) {
    ASSERT_EQ(dirty.odometry[i].header().stamp_ns(), clean.odometry[i].header().stamp_ns());
    ASSERT_EQ(dirty.odometry[i].position().z(), clean.odometry[i].position().z());
  }
}

TEST(ForceEstimatorComponent, OdometryDecimationPublishesEveryNthImuSample) {
  const sim::Scenario s = scenario("payload.yaml");
  ForceEstimatorComponentConfig c = config_for(s);
  c.odometry_decimation = 4;
  const RunRecord r = run_stack(s, 3.0, false, c);
  ASSERT_GT(r.odometry.size(), 100u);
  for (size_t i = 1; i < r.odometry.size(); ++i)
    ASSERT_EQ(r.odometry[i].header().stamp_ns() - r.odometry[i - 1].header().stamp_ns(), 10 * kNsPerMs) << i;
}

std::string config_error(const std::string& yaml) {
  try {
    ConfigNode root = ConfigNode::load_string(yaml, "fe.yaml");
    ForceEstimatorComponentConfig::load(root);
    root.finish();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ForceEstimatorComponentConfig, LoadsStrictlyAndNamesBadKeys) {
  EXPECT_EQ(config_error("odometry_decimation: 2\nestimator: {vehicle: {mass_kg: 1.13}}"), "");
  const std::string range = config_error("odometry_decimation: 0");
  EXPECT_NE(range.find("odometry_decimation"), std::string::npos) << range;
  const std::string unknown = config_error("odometry_rate: 100");
  EXPECT_NE(unknown.find("unknown key 'odometry_rate'"), std::string::npos) << unknown;
  const std::string nested = config_error("estimator: {window: {size: 1}}");
  EXPECT_NE(nested.find("estimator.window.size"), std::string::npos) << nested;
  EXPECT_EQ(config_error("thrust_source: commanded_setpoint\ncommanded_thrust_lead_s: 0.1"), "");
  const std::string source = config_error("thrust_source: esc");
  EXPECT_NE(source.find("thrust_source"), std::string::npos) << source;

  LockstepBus bus;
  ForceEstimatorComponentConfig c;
  c.estimator.mass_kg = -1.0;
  EXPECT_THROW(ForceEstimatorComponent(bus, c), std::invalid_argument);
}

}  // namespace
}  // namespace gust::force_estimator

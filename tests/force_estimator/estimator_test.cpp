// SlidingWindowEstimator without the simulator: configuration errors, input hygiene
// (NaN / out-of-order / duplicate samples dropped and counted), initialisation, hover.
#include <gtest/gtest.h>

#include <random>

#include "gust/core/config.hpp"
#include "gust/core/math.hpp"
#include "gust/force_estimator/force_statistics.hpp"
#include "gust/force_estimator/sliding_window_estimator.hpp"

namespace gust::force_estimator {
namespace {

using Vec3 = Eigen::Vector3d;

std::string load_error(const std::string& yaml) {
  try {
    ConfigNode root = ConfigNode::load_string(yaml, "fe.yaml");
    EstimatorConfig::load(root.child("estimator"));
    root.finish();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(EstimatorConfig, ShippedFileLoadsToTheDefaults) {
  ConfigNode root = ConfigNode::load_file(std::string(GUST_SOURCE_DIR) + "/config/force_estimator.yaml");
  const EstimatorConfig c = EstimatorConfig::load(root.child("estimator"));
  const ForceStatisticsOptions st = ForceStatisticsOptions::load(root.child("statistics"));
  root.finish();
  const ForceStatisticsOptions sd;
  EXPECT_DOUBLE_EQ(st.nominal_horizon_s, sd.nominal_horizon_s);
  EXPECT_DOUBLE_EQ(st.residual_quantile, sd.residual_quantile);
  EXPECT_DOUBLE_EQ(st.sigma_gain, sd.sigma_gain);
  EXPECT_DOUBLE_EQ(st.step_threshold, sd.step_threshold);
  EXPECT_EQ(st.step_samples, sd.step_samples);
  const EstimatorConfig d;
  EXPECT_EQ(c.window_size, d.window_size);
  EXPECT_DOUBLE_EQ(c.thrust_coefficient, d.thrust_coefficient);
  EXPECT_DOUBLE_EQ(c.force_random_walk, d.force_random_walk);
  EXPECT_DOUBLE_EQ(c.force_huber, d.force_huber);
  EXPECT_DOUBLE_EQ(c.max_solve_time_s, d.max_solve_time_s);
  EXPECT_DOUBLE_EQ(c.pose_timeout_s, d.pose_timeout_s);
  EXPECT_EQ(c.trust_region, d.trust_region);
  EXPECT_FALSE(d.validate().has_value());
}

TEST(EstimatorConfig, BadValuesNameTheField) {
  EXPECT_NE(load_error("estimator: {window: {size: 2}}").find("estimator.window.size"), std::string::npos);
  EXPECT_NE(load_error("estimator: {vehicle: {mass_kg: -1}}").find("estimator.vehicle.mass_kg"), std::string::npos);
  EXPECT_NE(load_error("estimator: {solver: {trust_region: gauss}}").find("estimator.solver.trust_region"),
            std::string::npos);
  // Cross-field rule: the timeout must exceed the keyframe period.
  const std::string e = load_error("estimator: {pose: {timeout_s: 0.04}}");
  EXPECT_NE(e.find("pose.timeout_s"), std::string::npos) << e;
  EXPECT_NE(e.find("window.keyframe_period_s"), std::string::npos) << e;
  // Unknown keys are rejected with the allowed ones named.
  const std::string u = load_error("estimator: {force: {randomwalk: 1}}");
  EXPECT_NE(u.find("randomwalk"), std::string::npos) << u;
  EXPECT_EQ(load_error("estimator: {force: {random_walk: 0.5}}"), "");
}

TEST(EstimatorConfig, ConstructorRejectsInvalidConfig) {
  EstimatorConfig c;
  c.accel_noise_sigma = 0.0;
  try {
    SlidingWindowEstimator est(c);
    FAIL() << "accepted a zero accelerometer noise";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("imu.accel_noise_sigma"), std::string::npos) << e.what();
  }
}

// Hovering vehicle at the origin with identity attitude: exact sensors plus noise.
struct Hover {
  std::mt19937_64 rng{11};
  EstimatorConfig cfg;
  Vec3 accel_bias{0.05, -0.03, 0.08};
  Vec3 force{0.0, 0.0, 0.0};  // world external force
  double thrust_scale = 1.0;
  bool commanded_thrust = false;  // feed the thrust with add_commanded_thrust (no rotor speeds)
  double w_hover() const {
    return std::sqrt(cfg.mass_kg * (kGravity - force.z()) / (4.0 * cfg.thrust_coefficient));
  }
  // Runs [t0, t1) feeding IMU (400 Hz), rotors (100 Hz), poses (20 Hz).
  void run(SlidingWindowEstimator* est, TimeNs t0, TimeNs t1, std::vector<ForceEstimate>* out,
           bool poses = true) {
    std::normal_distribution<double> n(0.0, 1.0);
    for (TimeNs t = t0; t < t1; t += 2'500'000) {
      // Level hover (vertical forces only): the accelerometer reads g (thrust plus the
      // external force, a = 0), the rotors carry g - F_z.
      ImuMeasurement m;
      m.stamp = t;
      m.accel = Vec3(0, 0, kGravity) + accel_bias + 0.02 * Vec3(n(rng), n(rng), n(rng));
      m.gyro = 0.002 * Vec3(n(rng), n(rng), n(rng));
      est->add_imu(m);
      if (t % (10 * kNsPerMs) == 0) {
        const double w = w_hover() * thrust_scale;
        if (commanded_thrust)
          est->add_commanded_thrust(t, 4.0 * cfg.thrust_coefficient * w * w / cfg.mass_kg);
        else
          est->add_rotor_speeds({t, Eigen::Vector4d::Constant(w)});
      }
      if (poses && t % (50 * kNsPerMs) == 0)
        est->add_pose({t, Vec3(0, 0, 1) + 0.003 * Vec3(n(rng), n(rng), n(rng)),
                       Eigen::Quaterniond::Identity(), 0.01, 0.005});
      est->process(out);
    }
  }
};

TEST(Estimator, InitialisesFromTheFirstPoseAndConverges) {
  Hover h;
  SlidingWindowEstimator est(h.cfg);
  std::vector<ForceEstimate> out;
  OdometryEstimate od;
  EXPECT_FALSE(est.odometry(&od));
  h.run(&est, 0, 100 * kNsPerMs, &out);
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out.front().stamp, 0);
  EXPECT_EQ(out.front().status, EstimateStatus::kInitializing);
  EXPECT_FALSE(out.front().valid);
  EXPECT_TRUE(out.front().accel_bias.isZero());
  h.run(&est, 100 * kNsPerMs, 8 * kNsPerSec, &out);
  const ForceEstimate& e = out.back();
  EXPECT_EQ(e.status, EstimateStatus::kOk);
  EXPECT_TRUE(e.valid);
  EXPECT_EQ(e.window_size, h.cfg.window_size);  // solved over a full window
  EXPECT_LT(e.force.norm(), 0.06) << e.force.transpose();
  // The pose says a = 0, so the IMU gives b_a and the thrust gives F, each on its own.
  EXPECT_LT((e.accel_bias - h.accel_bias).cwiseAbs().maxCoeff(), 0.03) << e.accel_bias.transpose();
  ASSERT_TRUE(est.odometry(&od));
  EXPECT_LT((od.position - Vec3(0, 0, 1)).norm(), 0.02);
  EXPECT_EQ(od.status, EstimateStatus::kOk);
  EXPECT_EQ(est.drops().total(), 0);
}

TEST(Estimator, ACommandedThrustFeedsTheSameDynamicsAsRotorSpeeds) {
  // Without ESC telemetry: the same thrust as a commanded value gives the same estimates.
  Hover a, b;
  a.force = b.force = Vec3(0, 0, -1.0);
  b.commanded_thrust = true;
  // Equal estimates need equal iterations: the 20 ms wall-time cap cut a slow solve (under
  // a sanitizer, on a loaded machine) at another iteration than its twin.
  a.cfg.max_solve_time_s = b.cfg.max_solve_time_s = 10.0;
  SlidingWindowEstimator ea(a.cfg), eb(b.cfg);
  std::vector<ForceEstimate> oa, ob;
  a.run(&ea, 0, 4 * kNsPerSec, &oa);
  b.run(&eb, 0, 4 * kNsPerSec, &ob);
  ASSERT_EQ(oa.size(), ob.size());
  for (size_t i = 0; i < oa.size(); ++i)
    EXPECT_TRUE(oa[i].force.isApprox(ob[i].force, 1e-9))
        << i << ": " << oa[i].force.transpose() << " vs " << ob[i].force.transpose();
  EXPECT_NEAR(ob.back().force.z(), -1.0, 0.08);
  eb.add_commanded_thrust(5 * kNsPerSec, std::nan(""));
  eb.add_commanded_thrust(5 * kNsPerSec, -1.0);
  eb.add_commanded_thrust(kNsPerSec, 9.8);
  EXPECT_EQ(eb.drops().rotor_invalid, 2);
  EXPECT_EQ(eb.drops().rotor_out_of_order, 1);
}

TEST(Estimator, VerticalForceIsSeparatedFromTheBias) {
  // A constant -1 m/s^2 vertical force from the start: the rotors carry m (g - F_z), the
  // IMU reads g plus its bias, the pose says a = 0: F = -1 and b_a,z = 0.08 are both
  // determined, neither leaks into the other.
  Hover h;
  h.force = Vec3(0, 0, -1.0);
  SlidingWindowEstimator est(h.cfg);
  std::vector<ForceEstimate> out;
  h.run(&est, 0, 8 * kNsPerSec, &out);
  EXPECT_NEAR(out.back().force.z(), -1.0, 0.08);
  EXPECT_NEAR(out.back().accel_bias.z(), 0.08, 0.05);
}

TEST(Estimator, BadSamplesAreDroppedAndCounted) {
  Hover h;
  SlidingWindowEstimator est(h.cfg);
  std::vector<ForceEstimate> out;
  h.run(&est, 0, 1 * kNsPerSec, &out);
  const size_t n_before = out.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const TimeNs t = 1 * kNsPerSec;
  est.add_imu({t, Vec3(nan, 0, 9.8), Vec3::Zero()});                      // NaN
  est.add_imu({t - 10 * kNsPerMs, Vec3(0, 0, 9.8), Vec3::Zero()});       // out of order
  est.add_imu({t - 2'500'000, Vec3(0, 0, 9.8), Vec3::Zero()});           // duplicate of the last
  est.add_rotor_speeds({t, Eigen::Vector4d(400, 400, -1, 400)});         // negative speed
  est.add_rotor_speeds({t - 10 * kNsPerMs, Eigen::Vector4d::Constant(400)});  // duplicate
  est.add_rotor_speeds({t - 20 * kNsPerMs, Eigen::Vector4d::Constant(400)});  // out of order
  est.add_pose({t, Vec3(0, 0, nan), Eigen::Quaterniond::Identity(), 0.01, 0.01});  // NaN
  est.add_pose({t, Vec3(0, 0, 1), Eigen::Quaterniond(0, 0, 0, 0), 0.01, 0.01});    // zero quaternion
  est.add_pose({t - 50 * kNsPerMs, Vec3(0, 0, 1), Eigen::Quaterniond::Identity(), 0.01, 0.01});  // duplicate
  est.add_pose({t - 100 * kNsPerMs, Vec3(0, 0, 1), Eigen::Quaterniond::Identity(), 0.01, 0.01});  // out of order
  const DropCounters& d = est.drops();
  EXPECT_EQ(d.imu_nonfinite, 1);
  EXPECT_EQ(d.imu_out_of_order, 1);
  EXPECT_EQ(d.imu_duplicate, 1);
  EXPECT_EQ(d.rotor_invalid, 1);
  EXPECT_EQ(d.rotor_duplicate, 1);
  EXPECT_EQ(d.rotor_out_of_order, 1);
  EXPECT_EQ(d.pose_invalid, 2);
  EXPECT_EQ(d.pose_duplicate, 1);
  EXPECT_EQ(d.pose_out_of_order, 1);
  EXPECT_EQ(d.total(), 10);
  // Nothing of that reached the window: it goes on as before.
  h.run(&est, 1 * kNsPerSec, 2 * kNsPerSec, &out);
  EXPECT_EQ(out.size(), n_before + 20);
  EXPECT_TRUE(out.back().valid);
  EXPECT_TRUE(out.back().force.allFinite());
  EXPECT_LT(out.back().force.norm(), 0.1);
}

TEST(Estimator, PoseLessKeyframesWhenPosesStopAndRecovery) {
  Hover h;
  SlidingWindowEstimator est(h.cfg);
  std::vector<ForceEstimate> out;
  h.run(&est, 0, 3 * kNsPerSec, &out);
  ASSERT_EQ(out.back().status, EstimateStatus::kOk);
  const double sigma_p_ok = out.back().position_sigma.x();
  const size_t n0 = out.size();
  h.run(&est, 3 * kNsPerSec, 5 * kNsPerSec, &out, /*poses=*/false);
  // Pose-less keyframes every period once the timeout passed: 2 s -> ~37 keyframes.
  const size_t degraded = out.size() - n0;
  EXPECT_GE(degraded, 34u);
  EXPECT_LE(degraded, 40u);
  EXPECT_EQ(out.back().status, EstimateStatus::kDegraded);
  EXPECT_FALSE(out.back().has_pose);
  EXPECT_TRUE(out.back().valid);  // F is still observed by IMU and thrust
  EXPECT_GT(out.back().position_sigma.x(), 3.0 * sigma_p_ok);  // growing covariance
  EXPECT_GT(out.back().position_sigma.x(), out[n0 + 5].position_sigma.x());
  OdometryEstimate od;
  ASSERT_TRUE(est.odometry(&od));
  EXPECT_EQ(od.status, EstimateStatus::kDegraded);
  h.run(&est, 5 * kNsPerSec, 6 * kNsPerSec, &out);
  EXPECT_EQ(out.back().status, EstimateStatus::kOk);
  EXPECT_LT(out.back().position_sigma.x(), 2.0 * sigma_p_ok);
  EXPECT_LT((out.back().position - Vec3(0, 0, 1)).norm(), 0.02);
  EXPECT_EQ(est.resets(), 0);
}

}  // namespace
}  // namespace gust::force_estimator

namespace gust::force_estimator {
namespace {

TEST(Estimator, SolveTimeCapIsHonoured) {
  // A cap far below one iteration: Ceres stops at once, the window keeps its
  // propagated guess, the summary says so and nothing breaks.
  Hover h;
  h.cfg.max_solve_time_s = 1e-9;
  SlidingWindowEstimator est(h.cfg);
  std::vector<ForceEstimate> out;
  std::vector<SolveSummary> sums;
  std::normal_distribution<double> n(0.0, 1.0);
  for (TimeNs t = 0; t < kNsPerSec; t += 2'500'000) {
    est.add_imu({t, Vec3(0, 0, kGravity), Vec3::Zero()});
    if (t % (10 * kNsPerMs) == 0) est.add_rotor_speeds({t, Eigen::Vector4d::Constant(h.w_hover())});
    if (t % (50 * kNsPerMs) == 0) est.add_pose({t, Vec3(0, 0, 1), Eigen::Quaterniond::Identity(), 0.01, 0.01});
    est.process(&out, &sums);
  }
  ASSERT_EQ(sums.size(), 20u);
  int capped = 0;
  for (const auto& s : sums) {
    capped += s.hit_time_cap;
    EXPECT_TRUE(s.usable) << s.to_string();
    EXPECT_LE(s.iterations_used, 1) << s.to_string();
  }
  EXPECT_GE(capped, 15);
  EXPECT_TRUE(out.back().force.allFinite());
}

}  // namespace
}  // namespace gust::force_estimator

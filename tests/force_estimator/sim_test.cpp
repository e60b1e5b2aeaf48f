// The estimator on the simulator: the bench scenario at looser thresholds (60 s, through
// many marginalisations), a null run, a thrust coefficient 5 % too high, pose dropout
// with latency and recovery.
#include <gtest/gtest.h>

#include "gust/force_estimator/sim_run.hpp"

namespace gust::force_estimator {
namespace {

using Vec3 = Eigen::Vector3d;

std::vector<ForceStep> bench_steps() {
  return {{10.0, {2.0, 0.0, 0.0}}, {18.0, {0.0, 0.0, 0.0}}, {20.0, {0.0, 0.0, -1.0}}};
}

const KeyframeRecord* at(const SimRunResult& r, double t) {
  for (const auto& k : r.keyframes)
    if (to_sec(k.estimate.stamp) >= t - 1e-9) return &k;
  return nullptr;
}

TEST(EstimatorOnSim, BenchScenarioSixtySeconds) {
  SimRunOptions o;
  o.duration_s = 60.0;
  o.steps = bench_steps();
  const SimRunResult r = run_on_sim(o);
  const ForceMetrics m = evaluate(r, o.steps);
  ASSERT_GT(m.samples, 1000);
  for (int a = 0; a < 3; ++a) EXPECT_LT(m.rmse_per_axis[a], 0.15) << "axis " << a;
  ASSERT_EQ(m.settle_ms.size(), 3u);
  for (double s : m.settle_ms) EXPECT_LE(s, 300.0);
  EXPECT_LT(m.bias_error_max, 0.05);
  EXPECT_LT(m.position_rmse_m, 0.03);
  EXPECT_LT(r.odometry_position_rmse_m, 0.05);
  // Consistency through ~1200 marginalisations: sigma neither wildly optimistic nor
  // useless, the window stays at its size, nothing reset or dropped.
  EXPECT_GT(m.nees_mean, 0.1);
  EXPECT_LT(m.nees_mean, 3.0);
  EXPECT_GT(m.within_3sigma, 0.97);
  int marginalized = 0;
  for (const auto& s : r.summaries) {
    marginalized += s.marginalized;
    EXPECT_TRUE(s.usable) << s.to_string();
  }
  EXPECT_GE(marginalized, static_cast<int>(r.summaries.size()) - 10);
  EXPECT_EQ(r.keyframes.back().estimate.window_size, EstimatorConfig{}.window_size);
  EXPECT_EQ(r.resets, 0);
  EXPECT_EQ(r.drops.total(), 0);
  // The late part (after ~50 s of marginalisation) is as good as the early part.
  Vec3 late = Vec3::Zero();
  int n = 0;
  for (const auto& k : r.keyframes)
    if (to_sec(k.estimate.stamp) > 45.0) {
      late += (k.estimate.force - k.true_force).cwiseAbs2();
      ++n;
    }
  ASSERT_GT(n, 100);
  EXPECT_LT((late / n).cwiseSqrt().maxCoeff(), 0.15);
  // No force absorbed into the bias across the steps: b_a just before a step and 1 s
  // after it agree.
  for (const ForceStep& s : o.steps) {
    const KeyframeRecord* before = at(r, s.t_s - 0.05);
    const KeyframeRecord* after = at(r, s.t_s + 1.0);
    ASSERT_TRUE(before && after);
    EXPECT_LT((after->estimate.accel_bias - before->estimate.accel_bias).cwiseAbs().maxCoeff(), 0.02)
        << "step at " << s.t_s;
    EXPECT_LT((after->estimate.accel_bias - r.true_accel_bias).cwiseAbs().maxCoeff(), 0.05);
  }
}

TEST(EstimatorOnSim, NullRunStaysNearZero) {
  SimRunOptions o;
  o.seed = 8;
  o.duration_s = 15.0;
  const SimRunResult r = run_on_sim(o);
  const ForceMetrics m = evaluate(r, {});
  EXPECT_LT(m.rmse_per_axis.maxCoeff(), 0.12);
  EXPECT_LT(m.bias_error_max, 0.05);
}

TEST(EstimatorOnSim, ThrustCoefficientTooHighShowsAsBodyZForce) {
  // The model thrust is 1.05 T: the estimator explains the missing 0.05 T as a force
  // along -body z, and the accelerometer bias stays right.
  SimRunOptions o;
  o.seed = 9;
  o.duration_s = 15.0;
  o.thrust_coefficient_scale = 1.05;
  const SimRunResult r = run_on_sim(o);
  Vec3 resid = Vec3::Zero(), offset = Vec3::Zero();
  int n = 0;
  double bias_err = 0.0;
  for (const auto& k : r.keyframes) {
    if (!k.estimate.valid || to_sec(k.estimate.stamp) < 5.0) continue;
    const Vec3 expected = -0.05 * k.true_thrust * (k.true_orientation * Vec3::UnitZ());
    offset += k.estimate.force - k.true_force;
    resid += k.estimate.force - k.true_force - expected;
    bias_err = std::max(bias_err, (k.estimate.accel_bias - r.true_accel_bias).cwiseAbs().maxCoeff());
    ++n;
  }
  ASSERT_GT(n, 150);
  offset /= n;
  resid /= n;
  EXPECT_NEAR(offset.z(), -0.05 * kGravity, 0.05);
  EXPECT_LT(resid.cwiseAbs().maxCoeff(), 0.03) << resid.transpose();
  EXPECT_LT(bias_err, 0.05);
}

TEST(EstimatorOnSim, PoseDropoutDegradesAndRecovers) {
  SimRunOptions o;
  o.seed = 10;
  o.duration_s = 14.0;
  o.pose_latency_s = 0.03;
  o.pose_dropouts = {{8.0, 10.0}};
  o.steps = {{9.0, {0.0, 1.0, 0.0}}};  // a step while blind
  const SimRunResult r = run_on_sim(o);
  EXPECT_EQ(r.resets, 0);
  const KeyframeRecord* before = at(r, 7.9);
  ASSERT_TRUE(before);
  EXPECT_EQ(before->estimate.status, EstimateStatus::kOk);
  int degraded = 0;
  double max_err = 0.0;
  const KeyframeRecord* last_blind = nullptr;
  for (const auto& k : r.keyframes) {
    const double t = to_sec(k.estimate.stamp);
    if (t < 8.2 || t >= 10.0) continue;
    EXPECT_EQ(k.estimate.status, EstimateStatus::kDegraded) << "t = " << t;
    EXPECT_FALSE(k.estimate.has_pose);
    degraded += k.estimate.status == EstimateStatus::kDegraded;
    if (t > 9.3) max_err = std::max(max_err, (k.estimate.force - k.true_force).cwiseAbs().maxCoeff());
    last_blind = &k;
  }
  EXPECT_GE(degraded, 30);
  // The force stays observed (IMU - thrust) and tracks the step made while blind.
  EXPECT_LT(max_err, 0.3);
  ASSERT_TRUE(last_blind);
  EXPECT_TRUE(last_blind->estimate.valid);
  // Covariance grows while blind.
  EXPECT_GT(last_blind->estimate.position_sigma.maxCoeff(), 3.0 * before->estimate.position_sigma.maxCoeff());
  // Back to full solutions once poses return (they arrive 30 ms late).
  const KeyframeRecord* after = at(r, 10.5);
  ASSERT_TRUE(after);
  EXPECT_EQ(after->estimate.status, EstimateStatus::kOk);
  EXPECT_TRUE(after->estimate.has_pose);
  EXPECT_LT((after->estimate.position - after->true_position).norm(), 0.03);
  EXPECT_LT(after->estimate.position_sigma.maxCoeff(), 2.0 * before->estimate.position_sigma.maxCoeff());
  const KeyframeRecord* end = at(r, 13.0);
  ASSERT_TRUE(end);
  EXPECT_LT((end->estimate.force - end->true_force).cwiseAbs().maxCoeff(), 0.3);
}

}  // namespace
}  // namespace gust::force_estimator

// ForceStatistics: the nominal force / residual bound split (issue 16).
#include "gust/force_estimator/force_statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace gust::force_estimator {
namespace {

constexpr TimeNs kPeriod = 50 * kNsPerMs;  // 20 Hz keyframes

// Exact discretisation of an OU process with stationary sigma and correlation time tau.
struct Ou {
  double sigma, tau, x = 0.0;
  double step(double dt, std::mt19937_64& rng) {
    const double a = std::exp(-dt / tau);
    std::normal_distribution<double> n(0.0, sigma * std::sqrt(1.0 - a * a));
    x = a * x + n(rng);
    return x;
  }
};

struct Coverage {
  double fraction = 0.0;  // residual samples |F_true - nominal| <= bound, all axes counted
  double mean_bound = 0.0;
  uint32_t steps = 0;
};

// Mean force + OU turbulence per axis, estimated with white noise of sigma_est.
Coverage run_ou(uint64_t seed, const Eigen::Vector3d& mean, double sigma, double tau, double sigma_est,
                double seconds) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_est);
  Ou ou[3] = {{sigma, tau}, {sigma, tau}, {sigma, tau}};
  ForceStatistics stats{ForceStatisticsOptions{}};
  const int n = static_cast<int>(seconds * 20);
  int inside = 0, total = 0;
  double bound_sum = 0.0;
  for (int k = 0; k < n; ++k) {
    Eigen::Vector3d truth, est;
    for (int i = 0; i < 3; ++i) {
      truth[i] = mean[i] + ou[i].step(0.05, rng);
      est[i] = truth[i] + noise(rng);
    }
    // The bound in force when this estimate arrives covers what the vehicle feels next.
    const ForceStatisticsOutput before = stats.output();
    stats.update(k * kPeriod, est, Eigen::Vector3d::Constant(sigma_est), true);
    if (k < 200 || !before.valid) continue;  // 10 s of warm-up
    for (int i = 0; i < 3; ++i) {
      ++total;
      if (std::abs(truth[i] - before.nominal[i]) <= before.residual_bound[i]) ++inside;
      bound_sum += before.residual_bound[i];
    }
  }
  return {static_cast<double>(inside) / total, bound_sum / total, stats.output().step_count};
}

TEST(ForceStatistics, BoundCoversOuTurbulenceResiduals) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    const Coverage c = run_ou(seed, {0.0, 1.6, 0.0}, 1.0, 0.5, 0.15, 600.0);
    EXPECT_GE(c.fraction, 0.95) << "seed " << seed;
    // Not a vacuous bound: about the 95 % quantile of a unit-sigma OU plus 2 sigma_est.
    EXPECT_LT(c.mean_bound, 3.2) << "seed " << seed;
    EXPECT_GT(c.mean_bound, 1.5) << "seed " << seed;
  }
}

TEST(ForceStatistics, SteadyWindGivesATightBoundAndTheMean) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  ForceStatistics stats{ForceStatisticsOptions{}};
  for (int k = 0; k < 400; ++k)
    stats.update(k * kPeriod, Eigen::Vector3d(2.0 + noise(rng), 1.0 + noise(rng), noise(rng)),
                 Eigen::Vector3d::Constant(0.1), true);
  const ForceStatisticsOutput& o = stats.output();
  ASSERT_TRUE(o.valid);
  EXPECT_NEAR(o.nominal.x(), 2.0, 0.05);
  EXPECT_NEAR(o.nominal.y(), 1.0, 0.05);
  EXPECT_NEAR(o.nominal.z(), 0.0, 0.05);
  EXPECT_LT(o.residual_bound.maxCoeff(), 0.5);  // 95 % of |N(0, 0.1)| ~ 0.2, + 2 x 0.1
  EXPECT_GT(o.residual_bound.minCoeff(), 0.25);
  EXPECT_EQ(o.step_count, 0u);
}

// A payload hooked on: -1.65 m/s^2 along z at t = 10 s. The nominal settles within
// step_samples keyframes (0.2 s), not after the 2 s horizon.
TEST(ForceStatistics, StepMovesTheNominalQuickly) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.1);
  ForceStatistics stats{ForceStatisticsOptions{}};
  const int step_k = 200;
  int settled_k = -1;
  for (int k = 0; k < 300; ++k) {
    const double fz = k >= step_k ? -1.65 : 0.0;
    const auto& o = stats.update(k * kPeriod, Eigen::Vector3d(noise(rng), 0.5 + noise(rng), fz + noise(rng)),
                                 Eigen::Vector3d::Constant(0.1), true);
    if (k >= step_k && settled_k < 0 && std::abs(o.nominal.z() + 1.65) < 0.15) settled_k = k;
  }
  ASSERT_GE(settled_k, step_k);
  EXPECT_LE((settled_k - step_k + 1) * 0.05, 0.25) << "settled " << (settled_k - step_k + 1) * 0.05 << " s after";
  EXPECT_EQ(stats.output().step_count, 1u);
  EXPECT_EQ(stats.output().last_step, (step_k + 3) * kPeriod);
  EXPECT_NEAR(stats.output().nominal.z(), -1.65, 0.1);
  EXPECT_NEAR(stats.output().nominal.y(), 0.5, 0.1);  // other axes untouched
  // The step's own residuals are not kept as turbulence.
  EXPECT_LT(stats.output().residual_bound.z(), 0.6);
}

TEST(ForceStatistics, TurbulenceIsNotMistakenForSteps) {
  const Coverage c = run_ou(5, {0.0, 1.6, 0.0}, 1.0, 0.5, 0.15, 300.0);
  EXPECT_LE(c.steps, 3u);  // 300 s of OU turbulence: at most a rare spurious restart
}

TEST(ForceStatistics, InvalidEstimatesAndGaps) {
  ForceStatistics stats{ForceStatisticsOptions{}};
  for (int k = 0; k < 4; ++k) stats.update(k * kPeriod, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Constant(0.1), true);
  EXPECT_FALSE(stats.output().valid);  // min_samples = 5
  stats.update(4 * kPeriod, Eigen::Vector3d(50, 0, 0), Eigen::Vector3d::Constant(0.1), false);
  EXPECT_FALSE(stats.output().valid);  // invalid estimates do not count
  stats.update(5 * kPeriod, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Constant(0.1), true);
  EXPECT_TRUE(stats.output().valid);
  EXPECT_NEAR(stats.output().nominal.x(), 1.0, 1e-12);
  // A 2 s gap (> max_gap_s) restarts the statistics.
  stats.update(45 * kPeriod, Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d::Constant(0.1), true);
  EXPECT_FALSE(stats.output().valid);
  EXPECT_NEAR(stats.output().nominal.x(), -1.0, 1e-12);
  const double nan = std::nan("");
  stats.update(46 * kPeriod, Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d::Constant(0.1), true);
  EXPECT_TRUE(stats.output().nominal.allFinite());
}

TEST(ForceStatistics, OptionsAreValidated) {
  ForceStatisticsOptions o;
  EXPECT_EQ(o.validate(), "");
  o.residual_quantile = 1.5;
  EXPECT_EQ(o.validate(), "residual_quantile = 1.5: must be in (0, 1]");
  EXPECT_THROW(ForceStatistics{o}, std::invalid_argument);
  o = {};
  o.step_samples = 0;
  EXPECT_EQ(o.validate(), "step_samples = 0: must be in [1, 100]");
}

}  // namespace
}  // namespace gust::force_estimator

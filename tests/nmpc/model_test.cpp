#include <gtest/gtest.h>

#include <random>

#include "gust/core/math.hpp"
#include "gust/nmpc/model.hpp"

namespace gust::nmpc {
namespace {

State random_state(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State x;
  for (int i = 0; i < kNx; ++i) x[i] = 2.0 * u(rng);
  x[kRoll] = 0.5 * u(rng);
  x[kPitch] = 0.5 * u(rng);
  x[kYaw] = 3.0 * u(rng);
  return x;
}

Input random_input(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Input v;
  v << u(rng), u(rng), u(rng), 9.81 + 3.0 * u(rng);
  return v;
}

TEST(Model, BodyZMatchesRotationConvention) {
  std::mt19937 rng(1);
  for (int i = 0; i < 20; ++i) {
    const State x = random_state(rng);
    const Eigen::Vector3d e = x.segment<3>(kRoll);
    const Eigen::Vector3d ref = euler_to_rotation(e).col(2);
    EXPECT_LT((body_z(e.x(), e.y(), e.z()) - ref).norm(), 1e-14);
  }
}

TEST(Model, DragOpposesHorizontalBodyVelocityAndHoverHolds) {
  ModelParams m;
  State x = State::Zero();
  x.segment<3>(kVel) << 1.0, -2.0, 0.5;
  const Eigen::Vector3d b(0.3, -0.2, 0.1);
  Input u = Input::Zero();
  u[kThrust] = hover_thrust(m, b);
  // Level attitude: hover thrust cancels gravity only if b has no horizontal part, so
  // compare with the formula: a = T e3 - kd [vx, vy, 0] + b - g e3.
  const State f = dynamics(m, x, u, b);
  const Eigen::Vector3d expected =
      Eigen::Vector3d(0, 0, u[kThrust]) - 0.33 * Eigen::Vector3d(1.0, -2.0, 0.0) + b -
      Eigen::Vector3d(0, 0, 9.81);
  EXPECT_LT((f.segment<3>(kVel) - expected).norm(), 1e-14);
  EXPECT_LT((f.segment<3>(kPos) - x.segment<3>(kVel)).norm(), 1e-15);
  // Tilted: drag = R diag(kd, kd, 0) R^T v.
  x.segment<3>(kRoll) << 0.3, -0.2, 1.1;
  const Eigen::Matrix3d r = euler_to_rotation(x.segment<3>(kRoll));
  const Eigen::Vector3d drag = r * Eigen::Vector3d(0.33, 0.33, 0).asDiagonal() * r.transpose() *
                               x.segment<3>(kVel);
  const State f2 = dynamics(m, x, u, b);
  const Eigen::Vector3d expected2 =
      r.col(2) * u[kThrust] - drag + b - Eigen::Vector3d(0, 0, 9.81);
  EXPECT_LT((f2.segment<3>(kVel) - expected2).norm(), 1e-13);
}

TEST(Model, ContinuousJacobiansMatchCentralDifferences) {
  ModelParams m;
  std::mt19937 rng(2);
  const Eigen::Vector3d b(0.5, -1.0, 0.2);
  for (int trial = 0; trial < 20; ++trial) {
    const State x = random_state(rng);
    const Input u = random_input(rng);
    MatA a;
    MatB bm;
    dynamics_jacobians(m, x, u, &a, &bm);
    const double h = 1e-6;
    for (int j = 0; j < kNx; ++j) {
      State xp = x, xm = x;
      xp[j] += h;
      xm[j] -= h;
      const State col = (dynamics(m, xp, u, b) - dynamics(m, xm, u, b)) / (2 * h);
      EXPECT_LT((col - a.col(j)).lpNorm<Eigen::Infinity>(), 1e-8) << "state " << j;
    }
    for (int j = 0; j < kNu; ++j) {
      Input up = u, um = u;
      up[j] += h;
      um[j] -= h;
      const State col = (dynamics(m, x, up, b) - dynamics(m, x, um, b)) / (2 * h);
      EXPECT_LT((col - bm.col(j)).lpNorm<Eigen::Infinity>(), 1e-8) << "input " << j;
    }
  }
}

TEST(Model, Rk4SensitivitiesMatchCentralDifferences) {
  ModelParams m;
  std::mt19937 rng(3);
  const Eigen::Vector3d b(-0.4, 0.8, -0.3);
  for (int trial = 0; trial < 20; ++trial) {
    const State x = random_state(rng);
    const Input u = random_input(rng);
    MatA a;
    MatB bm;
    const State next = rk4_step(m, x, u, b, &a, &bm);
    EXPECT_LT((next - rk4_step(m, x, u, b)).norm(), 1e-15);
    const double h = 1e-6;
    for (int j = 0; j < kNx; ++j) {
      State xp = x, xm = x;
      xp[j] += h;
      xm[j] -= h;
      const State col = (rk4_step(m, xp, u, b) - rk4_step(m, xm, u, b)) / (2 * h);
      EXPECT_LT((col - a.col(j)).lpNorm<Eigen::Infinity>(), 1e-9) << "state " << j;
    }
    for (int j = 0; j < kNu; ++j) {
      Input up = u, um = u;
      up[j] += h;
      um[j] -= h;
      const State col = (rk4_step(m, x, up, b) - rk4_step(m, x, um, b)) / (2 * h);
      EXPECT_LT((col - bm.col(j)).lpNorm<Eigen::Infinity>(), 1e-9) << "input " << j;
    }
  }
}

TEST(Model, Rk4IsFourthOrderAccurate) {
  // Halving the step must shrink the one-step error ~32x against a fine reference.
  ModelParams coarse;
  coarse.ts = 0.1;
  std::mt19937 rng(4);
  const State x0 = random_state(rng);
  const Input u = random_input(rng);
  const Eigen::Vector3d b(0.2, 0.1, 0.0);
  auto integrate = [&](double ts, int steps) {
    ModelParams m;
    m.ts = ts;
    State x = x0;
    for (int i = 0; i < steps; ++i) x = rk4_step(m, x, u, b);
    return x;
  };
  const State ref = integrate(0.1 / 1024, 1024);
  const double e1 = (integrate(0.1, 1) - ref).norm();
  const double e2 = (integrate(0.05, 2) - ref).norm();
  EXPECT_GT(e1 / e2, 12.0);  // 2^4 = 16 for the global error of a 4th-order method
}

}  // namespace
}  // namespace gust::nmpc

// FRS: the step integrals against Eigen's matrix exponential (Van Loan), and Monte Carlo
// containment of closed-loop error trajectories of the linearised system.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "gust/nmpc/frs.hpp"

namespace gust::nmpc {
namespace {

TEST(Frs, StepIntegralsMatchVanLoan) {
  std::mt19937 rng(21);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    MatA gamma;
    for (int i = 0; i < kNx; ++i)
      for (int j = 0; j < kNx; ++j) gamma(i, j) = g(rng) * (1.0 + 4.0 * trial);
    const double t = 0.05;
    MatA e;
    std::array<MatA, 3> gram;
    closed_loop_step(gamma, t, &e, &gram);
    const MatA ref_e = (gamma * t).exp();
    EXPECT_LT((e - ref_e).norm() / ref_e.norm(), 1e-10) << "trial " << trial;
    for (int i = 0; i < 3; ++i) {
      Eigen::Matrix<double, 2 * kNx, 2 * kNx> m = Eigen::Matrix<double, 2 * kNx, 2 * kNx>::Zero();
      State d = State::Zero();
      d[kVel + i] = 1.0;
      m.topLeftCorner<kNx, kNx>() = -gamma;
      m.topRightCorner<kNx, kNx>() = d * d.transpose();
      m.bottomRightCorner<kNx, kNx>() = gamma.transpose();
      const Eigen::Matrix<double, 2 * kNx, 2 * kNx> f = (m * t).exp();
      const MatA ref_g = f.bottomRightCorner<kNx, kNx>().transpose() * f.topRightCorner<kNx, kNx>();
      EXPECT_LT((gram[i] - ref_g).norm() / ref_g.norm(), 1e-9) << "trial " << trial << " axis " << i;
    }
  }
}

TEST(Frs, MinkowskiSumContainsBothSummands) {
  // Support functions add: h_sum(l) >= h_a(l) + h_b(l) for the outer sum.
  const Mat3 a = Eigen::Vector3d(1.0, 0.2, 0.05).asDiagonal();
  const Mat3 b = Eigen::Vector3d(0.01, 0.5, 0.3).asDiagonal();
  const Mat3 s = minkowski_sum(a, b);
  std::mt19937 rng(22);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d l(g(rng), g(rng), g(rng));
    EXPECT_GE(std::sqrt(l.dot(s * l)) + 1e-12, std::sqrt(l.dot(a * l)) + std::sqrt(l.dot(b * l)));
  }
  EXPECT_TRUE(minkowski_sum(a, Mat3::Zero()).isApprox(a));
}

struct Nominal {
  std::array<State, kN + 1> x;
  std::array<Input, kN + 1> u;
  std::array<MatA, kN> a;
  std::array<MatB, kN> b;
};

Nominal manoeuvre(const ModelParams& m) {
  // A banked, accelerating, yawing manoeuvre under a nominal force.
  Nominal n;
  const Eigen::Vector3d force(0.8, -0.5, 0.2);
  n.x[0] = State::Zero();
  n.x[0].segment<3>(kVel) << 1.0, 0.3, 0.0;
  for (int k = 0; k < kN; ++k) {
    n.u[k] << 0.4 * std::sin(0.3 * k), -0.3, 0.5, 10.5;
    n.x[k + 1] = rk4_step(m, n.x[k], n.u[k], force, &n.a[k], &n.b[k]);
  }
  n.u[kN] = n.u[kN - 1];
  return n;
}

// Fraction of stage samples of the closed-loop linear error system that leave the
// 9-D error sets (exact) or the position ellipsoids (both schemes).
struct Containment {
  double worst_full = 0;      // max e' E^-1 e
  double worst_position = 0;  // max p' Qext^-1 p
};

Containment sample(const SafeEllipsoids& ell, double wm, double r0, int samples, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  constexpr int kSub = 10;
  const double dt = 0.05 / kSub;
  // Exact zero-order-hold maps of each stage's substep: [e; w] -> e.
  std::array<MatA, kN> phi;
  std::array<Eigen::Matrix<double, kNx, 3>, kN> gam;
  for (int k = 0; k < kN; ++k) {
    Eigen::Matrix<double, kNx + 3, kNx + 3> m = Eigen::Matrix<double, kNx + 3, kNx + 3>::Zero();
    m.topLeftCorner<kNx, kNx>() = ell.gamma[k];
    m.block<3, 3>(kVel, kNx).setIdentity();
    const Eigen::Matrix<double, kNx + 3, kNx + 3> f = (m * dt).exp();
    phi[k] = f.topLeftCorner<kNx, kNx>();
    gam[k] = f.topRightCorner<kNx, 3>();
  }
  std::array<MatA, kN + 1> inv_full;
  std::array<Mat3, kN + 1> inv_pos;
  for (int k = 0; k <= kN; ++k) {
    inv_full[k] = ell.error_set[k].inverse();
    inv_pos[k] = ell.external[k].inverse();
  }
  Containment c;
  for (int s = 0; s < samples; ++s) {
    const int kind = s % 4;  // 0: bang-bang per substep, 1: constant corner, 2: uniform,
                             // 3: bang-bang switching once per stage
    State e;
    for (int i = 0; i < kNx; ++i) e[i] = g(rng);
    e *= r0 / e.norm();  // on the boundary of E_0
    Eigen::Vector3d corner(u(rng) > 0 ? wm : -wm, u(rng) > 0 ? wm : -wm, u(rng) > 0 ? wm : -wm);
    for (int k = 0; k <= kN; ++k) {
      c.worst_full = std::max(c.worst_full, e.dot(inv_full[k] * e));
      const Eigen::Vector3d p = e.head<3>();
      c.worst_position = std::max(c.worst_position, p.dot(inv_pos[k] * p));
      if (k == kN) break;
      Eigen::Vector3d w_stage(u(rng) > 0 ? wm : -wm, u(rng) > 0 ? wm : -wm, u(rng) > 0 ? wm : -wm);
      for (int j = 0; j < kSub; ++j) {
        Eigen::Vector3d w;
        if (kind == 0) w = Eigen::Vector3d(u(rng) > 0 ? wm : -wm, u(rng) > 0 ? wm : -wm,
                                           u(rng) > 0 ? wm : -wm);
        else if (kind == 1) w = corner;
        else if (kind == 2) w = wm * Eigen::Vector3d(u(rng), u(rng), u(rng));
        else w = w_stage;
        e = phi[k] * e + gam[k] * w;
      }
    }
  }
  return c;
}

TEST(Frs, ExactPropagationContainsSampledErrorTrajectories) {
  ModelParams m;
  FrsOptions o;
  const Nominal n = manoeuvre(m);
  FrsPropagator frs(o, m);
  SafeEllipsoids ell;
  frs.compute(n.x, n.u, n.a, n.b, &ell);
  // The closed loop must be stabilised by the LQR gains (bounded growth).
  for (int k = 0; k < kN; ++k) EXPECT_TRUE(ell.gain[k].allFinite());
  const Containment c = sample(ell, o.disturbance_bound, o.initial_radius, 2000, 23);
  EXPECT_LE(c.worst_full, 1.0 + 1e-9);
  EXPECT_LE(c.worst_position, 1.0 + 1e-9);
  // Not vacuous: the sets grow along the horizon and samples come close to the boundary.
  EXPECT_GT(ell.external[kN].trace(), 4.0 * ell.external[0].trace());
  EXPECT_GT(c.worst_position, 0.3);
  // Safe ellipsoid contains the body ellipsoid and the error ellipsoid.
  for (int k = 0; k <= kN; ++k) {
    EXPECT_GE(ell.safe[k].trace(), ell.external[k].trace());
    EXPECT_GE(ell.safe[k].trace(), 2 * 0.22 * 0.22 + 0.13 * 0.13 - 1e-12);
  }
}

TEST(Frs, ReleasedAccumulatorMissesSampledErrorTrajectories) {
  // Why the NMPC uses kExact: the released scheme (sets summed before the map, one map
  // applied) under-approximates the position spread of the error.
  // An initial velocity error drifts into position over many stages: the accumulator
  // maps E_0 by one stage only.
  ModelParams m;
  FrsOptions o;
  o.propagation = FrsPropagation::kAccumulator;
  o.initial_radius = 0.3;
  o.lqr_state_weight.setConstant(0.05);
  const Nominal n = manoeuvre(m);
  FrsPropagator frs(o, m);
  SafeEllipsoids ell;
  frs.compute(n.x, n.u, n.a, n.b, &ell);
  const Containment c = sample(ell, o.disturbance_bound, o.initial_radius, 1000, 24);
  EXPECT_GT(c.worst_position, 1.0);
  // The exact propagation holds on the same case.
  o.propagation = FrsPropagation::kExact;
  FrsPropagator exact(o, m);
  exact.compute(n.x, n.u, n.a, n.b, &ell);
  const Containment ce = sample(ell, o.disturbance_bound, o.initial_radius, 1000, 24);
  EXPECT_LE(ce.worst_full, 1.0 + 1e-9);
}

}  // namespace
}  // namespace gust::nmpc

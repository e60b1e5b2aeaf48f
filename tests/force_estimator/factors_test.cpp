// Analytic Jacobians of every factor against central differences on the state manifold,
// the Ceres adapter against Ceres' own manifold, preintegration means and bias Jacobians.
#include <gtest/gtest.h>

#include <ceres/manifold.h>

#include <random>

#include "gust/force_estimator/factors.hpp"
#include "gust/force_estimator/preintegration.hpp"
#include "gust/force_estimator/so3.hpp"

namespace gust::force_estimator {
namespace {

using namespace layout;
using Vec3 = Eigen::Vector3d;

Vec3 rnd3(std::mt19937_64* g, double s) {
  std::normal_distribution<double> n(0.0, s);
  return Vec3(n(*g), n(*g), n(*g));
}

KeyframeState random_state(std::mt19937_64* g) {
  KeyframeState s;
  s.p() = rnd3(g, 2.0);
  s.q() = quat_exp(rnd3(g, 1.0));
  s.v() = rnd3(g, 1.0);
  s.ba() = rnd3(g, 0.1);
  s.bg() = rnd3(g, 0.02);
  s.f() = rnd3(g, 1.0);
  return s;
}

// 50 ms of IMU at 400 Hz and thrust at 100 Hz on a tumbling, accelerating body.
Preintegration make_preintegration(std::mt19937_64* g, double drag = 0.33) {
  std::vector<ImuMeasurement> imu;
  const TimeNs t0 = 1'000'000'000, t1 = t0 + 50 * kNsPerMs;
  for (TimeNs t = t0 - 2'500'000; t <= t1 + 2'500'000; t += 2'500'000) {
    ImuMeasurement m;
    m.stamp = t;
    m.accel = Vec3(0.5, -0.3, 9.9) + rnd3(g, 0.3);
    m.gyro = Vec3(0.8, -0.5, 1.2) + rnd3(g, 0.2);
    imu.push_back(m);
  }
  std::vector<ThrustSample> thrust;
  for (TimeNs t = t0 - 10 * kNsPerMs; t <= t1 + 10 * kNsPerMs; t += 10 * kNsPerMs)
    thrust.push_back({t, 9.6 + std::normal_distribution<double>(0.0, 0.2)(*g)});
  PreintegrationNoise noise;
  noise.accel = 0.05 * 0.05 / 400;
  noise.gyro = 0.0068 * 0.0068 / 400;
  noise.accel_walk = 1e-3 * 1e-3;
  noise.gyro_walk = 4e-5 * 4e-5;
  noise.thrust = Vec3(0.05 * 0.05, 0.05 * 0.05, 0.2 * 0.2) / 100;
  Preintegration pre(t0, t1, imu, thrust, drag, noise);
  pre.integrate(Vec3(0.02, -0.01, 0.03), Vec3(0.003, -0.002, 0.001));
  return pre;
}

// Max |analytic - numeric| / max(1, |numeric|) over all Jacobian entries.
double jacobian_error(const Factor& f, std::vector<KeyframeState> x) {
  const int m = f.residual_size(), n = f.num_keyframes();
  std::vector<const double*> ptr;
  for (auto& s : x) ptr.push_back(s.x.data());
  Eigen::VectorXd r(m);
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, kTangent, Eigen::RowMajor>> j(n);
  std::vector<double*> jp;
  for (int k = 0; k < n; ++k) {
    j[k].resize(m, kTangent);
    jp.push_back(j[k].data());
  }
  EXPECT_TRUE(f.evaluate(ptr.data(), r.data(), jp.data()));
  double worst = 0.0;
  const double h = 1e-6;
  for (int k = 0; k < n; ++k) {
    for (int c = 0; c < kTangent; ++c) {
      Eigen::Matrix<double, kTangent, 1> d = Eigen::Matrix<double, kTangent, 1>::Zero();
      std::vector<KeyframeState> xp = x, xm = x;
      d[c] = h;
      state_plus(x[k].x.data(), d.data(), xp[k].x.data());
      d[c] = -h;
      state_plus(x[k].x.data(), d.data(), xm[k].x.data());
      std::vector<const double*> pp, pm;
      for (int i = 0; i < n; ++i) {
        pp.push_back(xp[i].x.data());
        pm.push_back(xm[i].x.data());
      }
      Eigen::VectorXd rp(m), rm(m);
      f.evaluate(pp.data(), rp.data(), nullptr);
      f.evaluate(pm.data(), rm.data(), nullptr);
      const Eigen::VectorXd num = (rp - rm) / (2 * h);
      for (int i = 0; i < m; ++i) worst = std::max(worst, std::abs(j[k](i, c) - num[i]));
    }
  }
  // Relative to the largest entry: whitened Jacobians span many orders of magnitude and
  // the central difference carries round-off of the residual's own size.
  double scale = 1.0;
  for (int k = 0; k < n; ++k) scale = std::max(scale, j[k].cwiseAbs().maxCoeff());
  return worst / scale;
}

TEST(So3, ExpLogAndJacobians) {
  std::mt19937_64 g(1);
  for (int i = 0; i < 20; ++i) {
    const Vec3 phi = rnd3(&g, 1.0);
    EXPECT_LT((quat_log(quat_exp(phi)) - phi).norm(), 1e-12);
    EXPECT_LT((so3_exp(phi) - quat_exp(phi).toRotationMatrix()).norm(), 1e-12);
    EXPECT_LT((so3_right_jacobian(phi) * so3_right_jacobian_inv(phi) - Eigen::Matrix3d::Identity()).norm(), 1e-10);
    // Exp(phi + d) ~= Exp(phi) Exp(Jr d)
    const Vec3 d = rnd3(&g, 1e-6);
    const Eigen::Matrix3d lhs = so3_exp(phi + d), rhs = so3_exp(phi) * so3_exp(so3_right_jacobian(phi) * d);
    EXPECT_LT((lhs - rhs).norm(), 1e-11);
  }
}

TEST(Preintegration, ConstantInputsMatchClosedForm) {
  // No rotation, constant specific force a: alpha = a dt^2 / 2, beta = a dt; thrust T:
  // alpha_T = T e_z dt^2 / 2, gamma = (a - T e_z) dt.
  std::vector<ImuMeasurement> imu;
  const Vec3 a(0.3, -0.2, 9.5);
  for (TimeNs t = 0; t <= 100 * kNsPerMs; t += 2'500'000) imu.push_back({t, a, Vec3::Zero()});
  std::vector<ThrustSample> thrust;
  for (TimeNs t = 0; t <= 100 * kNsPerMs; t += 10 * kNsPerMs) thrust.push_back({t, 9.0});
  Preintegration pre(10 * kNsPerMs, 60 * kNsPerMs, imu, thrust, 0.0, PreintegrationNoise{});
  const double dt = 0.05;
  EXPECT_NEAR(pre.dt(), dt, 1e-15);
  EXPECT_LT((pre.alpha() - 0.5 * a * dt * dt).norm(), 1e-12);
  EXPECT_LT((pre.beta() - a * dt).norm(), 1e-12);
  EXPECT_LT((pre.alpha_thrust() - Vec3(0, 0, 4.5 * dt * dt)).norm(), 1e-12);
  EXPECT_LT((pre.gamma() - (a - Vec3(0, 0, 9.0)) * dt).norm(), 1e-12);
  EXPECT_LT(pre.delta_q().vec().norm(), 1e-15);
  // Constant rate about z: dR = Exp(w dt).
  for (auto& m : imu) m.gyro = Vec3(0, 0, 1.5);
  Preintegration rot(0, 40 * kNsPerMs, imu, {}, 0.0, PreintegrationNoise{});
  EXPECT_NEAR(quat_log(rot.delta_q()).z(), 1.5 * 0.04, 1e-12);
}

TEST(Preintegration, BiasJacobiansMatchReintegration) {
  std::mt19937_64 g(2);
  Preintegration base = make_preintegration(&g);
  using P = Preintegration;
  const double h = 1e-6;
  for (int b = 0; b < 6; ++b) {
    Vec3 ba = base.ba_lin(), bg = base.bg_lin();
    (b < 3 ? ba : bg)[b % 3] += h;
    Preintegration p2 = base;
    p2.integrate(ba, bg);
    const int col = b;  // bias_jacobian columns: [b_a | b_g]
    auto check = [&](int row, const Vec3& num) {
      const Vec3 ana = base.bias_jacobian().block<3, 1>(row, col);
      EXPECT_LT((ana - num).norm(), 1e-6 * std::max(1.0, num.norm()))
          << "row " << row << " bias column " << col << " analytic " << ana.transpose()
          << " numeric " << num.transpose();
    };
    check(P::kAlpha, (p2.alpha() - base.alpha()) / h);
    check(P::kBeta, (p2.beta() - base.beta()) / h);
    check(P::kTheta, quat_log(base.delta_q().conjugate() * p2.delta_q()) / h);
    check(P::kAlphaT, (p2.alpha_thrust() - base.alpha_thrust()) / h);
    check(P::kBetaT, (p2.beta_thrust() - base.beta_thrust()) / h);
    check(P::kGamma, (p2.gamma() - base.gamma()) / h);
  }
}

TEST(Preintegration, CovarianceGrowsWithTheNoise) {
  // At rest, Cov(beta) ~= N_a^2 dt and Cov(gamma) ~= (N_a^2 + N_T^2) dt on body z, and
  // beta_T / gamma share the thrust noise with opposite signs (negative covariance).
  std::vector<ImuMeasurement> imu;
  for (TimeNs t = 0; t <= 50 * kNsPerMs; t += 2'500'000) imu.push_back({t, Vec3(0, 0, 9.81), Vec3::Zero()});
  std::vector<ThrustSample> thrust;
  for (TimeNs t = 0; t <= 50 * kNsPerMs; t += 10 * kNsPerMs) thrust.push_back({t, 9.81});
  PreintegrationNoise n;
  n.accel = 0.05 * 0.05 / 400;
  n.thrust = Vec3(1e-4, 1e-4, 0.2 * 0.2 / 100);
  Preintegration pre(0, 50 * kNsPerMs, imu, thrust, 0.0, n);
  using P = Preintegration;
  const auto& c = pre.covariance();
  EXPECT_NEAR(c(P::kBeta + 2, P::kBeta + 2), n.accel * 0.05, 1e-12);
  EXPECT_NEAR(c(P::kGamma + 2, P::kGamma + 2), (n.accel + n.thrust.z()) * 0.05, 1e-10);
  EXPECT_NEAR(c(P::kBetaT + 2, P::kGamma + 2), -n.thrust.z() * 0.05, 1e-10);
}

TEST(Factors, ImuJacobiansMatchNumeric) {
  std::mt19937_64 g(3);
  for (int trial = 0; trial < 5; ++trial) {
    const Preintegration pre = make_preintegration(&g);
    ImuFactor f(&pre);
    EXPECT_LT(jacobian_error(f, {random_state(&g), random_state(&g)}), 1e-6);
  }
}

TEST(Factors, DynamicsJacobiansMatchNumeric) {
  std::mt19937_64 g(4);
  for (int trial = 0; trial < 5; ++trial) {
    const Preintegration pre = make_preintegration(&g);
    DynamicsFactor f(&pre);
    EXPECT_LT(jacobian_error(f, {random_state(&g), random_state(&g)}), 1e-6);
  }
}

TEST(Factors, PoseWalkPriorJacobiansMatchNumeric) {
  std::mt19937_64 g(5);
  const KeyframeState a = random_state(&g), b = random_state(&g);
  PoseFactor pose(Vec3(1, 2, 3), quat_exp(Vec3(0.3, -0.2, 1.0)), 0.01, 0.01);
  EXPECT_LT(jacobian_error(pose, {a}), 1e-6);
  ForceWalkFactor walk(0.05, 0.2, 1.0);
  EXPECT_LT(jacobian_error(walk, {a, b}), 1e-6);
  Eigen::MatrixXd j = Eigen::MatrixXd::Random(12, kTangent);
  Eigen::VectorXd r0 = Eigen::VectorXd::Random(12);
  PriorFactor prior(a, j, r0);
  EXPECT_LT(jacobian_error(prior, {b}), 1e-6);
}

TEST(Factors, ResidualsVanishOnConsistentStates) {
  // State j predicted exactly from i with the preintegrated deltas (no drag, no force):
  // the IMU residual is zero; with F_j = R_i gamma / dt the dynamics' e_F is zero.
  std::mt19937_64 g(6);
  Preintegration pre = make_preintegration(&g, 0.0);
  KeyframeState i = random_state(&g);
  i.ba() = pre.ba_lin();
  i.bg() = pre.bg_lin();
  KeyframeState j = i;
  const double dt = pre.dt();
  const Vec3 gv(0, 0, kGravity);
  const Eigen::Quaterniond qi = i.q();
  j.p() = i.p() + i.v() * dt - 0.5 * gv * dt * dt + qi * pre.alpha();
  j.v() = i.v() - gv * dt + qi * pre.beta();
  j.q() = qi * pre.delta_q();
  j.f() = qi * (pre.gamma() / dt);
  const double* x[2] = {i.x.data(), j.x.data()};
  Eigen::Matrix<double, 15, 1> r;
  ImuFactor imu(&pre);
  imu.evaluate(x, r.data(), nullptr);
  EXPECT_LT(r.norm(), 1e-5);
  // e_F alone (the others need the thrust to explain the motion exactly).
  DynamicsFactor dyn(&pre);
  Eigen::Matrix<double, 9, 1> rd, rd2;
  dyn.evaluate(x, rd.data(), nullptr);
  j.f() += Vec3(0.1, 0, 0);
  dyn.evaluate(x, rd2.data(), nullptr);
  EXPECT_GT((rd2 - rd).norm(), 1.0);  // F is weighted: it is observable
}

TEST(Factors, CeresAdapterMatchesCeresManifold) {
  // J_ambient * PlusJacobian must be the derivative along Ceres' own Plus (whose tangent
  // is half our rotation vector).
  std::mt19937_64 g(7);
  const Preintegration pre = make_preintegration(&g);
  ImuFactor f(&pre);
  FactorCostFunction cost(&f);
  KeyframeState a = random_state(&g), b = random_state(&g);
  const double* x[2] = {a.x.data(), b.x.data()};
  Eigen::Matrix<double, 15, 1> r;
  Eigen::Matrix<double, 15, kAmbient, Eigen::RowMajor> ja, jb;
  double* jac[2] = {ja.data(), jb.data()};
  ASSERT_TRUE(cost.Evaluate(x, r.data(), jac));
  auto manifold = make_state_manifold();
  Eigen::Matrix<double, kAmbient, kTangent, Eigen::RowMajor> plus;
  manifold->PlusJacobian(a.x.data(), plus.data());
  const Eigen::Matrix<double, 15, kTangent> jt = ja * plus;
  const double h = 1e-6;
  double worst = 0;
  for (int c = 0; c < kTangent; ++c) {
    Eigen::Matrix<double, kTangent, 1> d = Eigen::Matrix<double, kTangent, 1>::Zero();
    KeyframeState ap, am;
    d[c] = h;
    manifold->Plus(a.x.data(), d.data(), ap.x.data());
    d[c] = -h;
    manifold->Plus(a.x.data(), d.data(), am.x.data());
    Eigen::Matrix<double, 15, 1> rp, rm;
    const double* xp[2] = {ap.x.data(), b.x.data()};
    const double* xm[2] = {am.x.data(), b.x.data()};
    cost.Evaluate(xp, rp.data(), nullptr);
    cost.Evaluate(xm, rm.data(), nullptr);
    const Eigen::Matrix<double, 15, 1> num = (rp - rm) / (2 * h);
    for (int i = 0; i < 15; ++i) worst = std::max(worst, std::abs(jt(i, c) - num[i]));
  }
  EXPECT_LT(worst / std::max(1.0, jt.cwiseAbs().maxCoeff()), 1e-6);
}

}  // namespace
}  // namespace gust::force_estimator

namespace gust::force_estimator {
namespace {

// A factor whose Jacobian is off by a small drag-sized term in one entry: the check
// must see it (so a passing check means something).
class Tampered final : public Factor {
 public:
  explicit Tampered(const Factor* f) : f_(f) {}
  int residual_size() const override { return f_->residual_size(); }
  int num_keyframes() const override { return f_->num_keyframes(); }
  bool evaluate(const double* const* x, double* r, double* const* j) const override {
    const bool ok = f_->evaluate(x, r, j);
    if (j && j[0]) j[0][3 * layout::kTangent + layout::kDv] *= 1.01;  // row 3, d/dv_i
    return ok;
  }

 private:
  const Factor* f_;
};

TEST(Factors, JacobianCheckDetectsASmallError) {
  std::mt19937_64 g(8);
  const Preintegration pre = make_preintegration(&g);
  DynamicsFactor f(&pre);
  Tampered t(&f);
  const KeyframeState a = random_state(&g), b = random_state(&g);
  EXPECT_LT(jacobian_error(f, {a, b}), 1e-6);
  EXPECT_GT(jacobian_error(t, {a, b}), 1e-5);  // >= 10x the pass tolerance
}

}  // namespace
}  // namespace gust::force_estimator

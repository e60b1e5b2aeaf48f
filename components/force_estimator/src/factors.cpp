#include "gust/force_estimator/factors.hpp"

#include <ceres/manifold.h>
#include <ceres/product_manifold.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "gust/core/math.hpp"
#include "gust/force_estimator/so3.hpp"

namespace gust::force_estimator {

using namespace layout;
using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;
template <int R>
using JacMap = Eigen::Map<Eigen::Matrix<double, R, kTangent, Eigen::RowMajor>>;

namespace {
const Vec3 kG(0.0, 0.0, kGravity);  // minus the world gravity vector

Vec3 vec(const double* x, int off) { return Vec3(x + off); }
Eigen::Quaterniond quat(const double* x) { return Eigen::Quaterniond(x + kQ).normalized(); }

// A right-perturbation Jacobian column block on theta becomes the tangent's (left) one.
template <class M>
void to_left(M* j, const Mat3& r) {
  j->template middleCols<3>(kDq) = (j->template middleCols<3>(kDq) * r.transpose()).eval();
}
}  // namespace

void state_plus(const double* x, const double* delta, double* out) {
  for (int i = 0; i < 3; ++i) out[kP + i] = x[kP + i] + delta[kDp + i];
  const Eigen::Quaterniond q =
      (quat_exp(Vec3(delta + kDq)) * Eigen::Quaterniond(x + kQ)).normalized();
  Eigen::Map<Eigen::Quaterniond>(out + kQ) = q;
  for (int i = 0; i < 12; ++i) out[kV + i] = x[kV + i] + delta[kDv + i];
}

Eigen::Matrix<double, kTangent, 1> state_minus(const double* y, const double* x) {
  Eigen::Matrix<double, kTangent, 1> d;
  d.segment<3>(kDp) = vec(y, kP) - vec(x, kP);
  d.segment<3>(kDq) = quat_log(quat(y) * quat(x).conjugate());
  for (int i = 0; i < 12; ++i) d[kDv + i] = y[kV + i] - x[kV + i];
  return d;
}

Eigen::MatrixXd sqrt_information(const Eigen::MatrixXd& cov, double floor) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (cov + cov.transpose()));
  Eigen::VectorXd s = es.eigenvalues();
  const double smax = std::max(s.maxCoeff(), 1e-300);
  for (int i = 0; i < s.size(); ++i) s[i] = 1.0 / std::sqrt(std::max(s[i], floor * smax));
  return s.asDiagonal() * es.eigenvectors().transpose();
}

// ---------------------------------------------------------------- IMU

ImuFactor::ImuFactor(const Preintegration* pre) : pre_(pre) { update_weight(); }

void ImuFactor::update_weight() {
  sqrt_info_ = sqrt_information(pre_->covariance().topLeftCorner<15, 15>());
}

bool ImuFactor::evaluate(const double* const* x, double* residual, double* const* jacobians) const {
  using P = Preintegration;
  const double* xi = x[0];
  const double* xj = x[1];
  const Vec3 pi = vec(xi, kP), vi = vec(xi, kV), bai = vec(xi, kBa), bgi = vec(xi, kBg);
  const Vec3 pj = vec(xj, kP), vj = vec(xj, kV), baj = vec(xj, kBa), bgj = vec(xj, kBg);
  const Eigen::Quaterniond qi = quat(xi), qj = quat(xj);
  const Mat3 ri = qi.toRotationMatrix(), rj = qj.toRotationMatrix(), riT = ri.transpose();
  const double dt = pre_->dt();
  const Vec3 dba = bai - pre_->ba_lin(), dbg = bgi - pre_->bg_lin();

  const Mat3 ja_ba = pre_->jac(P::kAlpha, P::kBa), ja_bg = pre_->jac(P::kAlpha, P::kBg);
  const Mat3 jb_ba = pre_->jac(P::kBeta, P::kBa), jb_bg = pre_->jac(P::kBeta, P::kBg);
  const Mat3 jq_bg = pre_->jac(P::kTheta, P::kBg);
  const Vec3 alpha = pre_->alpha() + ja_ba * dba + ja_bg * dbg;
  const Vec3 beta = pre_->beta() + jb_ba * dba + jb_bg * dbg;
  const Eigen::Quaterniond gam = (pre_->delta_q() * quat_exp(jq_bg * dbg)).normalized();

  const Vec3 yp = riT * (pj - pi - vi * dt + 0.5 * kG * dt * dt);
  const Vec3 yv = riT * (vj - vi + kG * dt);
  Eigen::Matrix<double, 15, 1> r;
  r.segment<3>(0) = yp - alpha;
  r.segment<3>(3) = quat_log(gam.conjugate() * qi.conjugate() * qj);
  r.segment<3>(6) = yv - beta;
  r.segment<3>(9) = baj - bai;
  r.segment<3>(12) = bgj - bgi;
  Eigen::Map<Eigen::Matrix<double, 15, 1>> out(residual);
  out = sqrt_info_ * r;

  if (jacobians) {
    const Vec3 rq = r.segment<3>(3);
    const Mat3 jrinv = so3_right_jacobian_inv(rq);
    if (jacobians[0]) {
      JacMap<15> j(jacobians[0]);
      Eigen::Matrix<double, 15, kTangent> a = Eigen::Matrix<double, 15, kTangent>::Zero();
      a.block<3, 3>(0, kDp) = -riT;
      a.block<3, 3>(0, kDq) = skew(yp);
      a.block<3, 3>(0, kDv) = -riT * dt;
      a.block<3, 3>(0, kDba) = -ja_ba;
      a.block<3, 3>(0, kDbg) = -ja_bg;
      a.block<3, 3>(3, kDq) = -jrinv * rj.transpose() * ri;
      a.block<3, 3>(3, kDbg) = -jrinv * so3_exp(rq).transpose() *
                               so3_right_jacobian(jq_bg * dbg) * jq_bg;
      a.block<3, 3>(6, kDq) = skew(yv);
      a.block<3, 3>(6, kDv) = -riT;
      a.block<3, 3>(6, kDba) = -jb_ba;
      a.block<3, 3>(6, kDbg) = -jb_bg;
      a.block<3, 3>(9, kDba) = -Mat3::Identity();
      a.block<3, 3>(12, kDbg) = -Mat3::Identity();
      to_left(&a, ri);
      j = sqrt_info_ * a;
    }
    if (jacobians[1]) {
      JacMap<15> j(jacobians[1]);
      Eigen::Matrix<double, 15, kTangent> a = Eigen::Matrix<double, 15, kTangent>::Zero();
      a.block<3, 3>(0, kDp) = riT;
      a.block<3, 3>(3, kDq) = jrinv;
      a.block<3, 3>(6, kDv) = riT;
      a.block<3, 3>(9, kDba) = Mat3::Identity();
      a.block<3, 3>(12, kDbg) = Mat3::Identity();
      to_left(&a, rj);
      j = sqrt_info_ * a;
    }
  }
  return out.allFinite();
}

// ---------------------------------------------------------------- dynamics

DynamicsFactor::DynamicsFactor(const Preintegration* pre) : pre_(pre) {
  if (!pre_->has_thrust()) {
    std::fprintf(stderr, "DynamicsFactor: preintegration without thrust samples\n");
    std::abort();
  }
  update_weight();
}

void DynamicsFactor::update_weight() {
  using P = Preintegration;
  // Residual noise = -[d alpha_T; d beta_T; d gamma / dt].
  Eigen::Matrix<double, 9, 9> c = pre_->covariance().block<9, 9>(P::kAlphaT, P::kAlphaT);
  const double s = 1.0 / pre_->dt();
  c.block<3, 9>(6, 0) *= s;
  c.block<9, 3>(0, 6) *= s;
  sqrt_info_ = sqrt_information(c);
}

bool DynamicsFactor::evaluate(const double* const* x, double* residual,
                              double* const* jacobians) const {
  using P = Preintegration;
  const double* xi = x[0];
  const double* xj = x[1];
  const Vec3 pi = vec(xi, kP), vi = vec(xi, kV), bai = vec(xi, kBa), bgi = vec(xi, kBg);
  const Vec3 pj = vec(xj, kP), vj = vec(xj, kV), fj = vec(xj, kF);
  const Mat3 ri = quat(xi).toRotationMatrix(), riT = ri.transpose();
  const double dt = pre_->dt();
  const Vec3 dba = bai - pre_->ba_lin(), dbg = bgi - pre_->bg_lin();

  const Mat3 jat_bg = pre_->jac(P::kAlphaT, P::kBg), jbt_bg = pre_->jac(P::kBetaT, P::kBg);
  const Mat3 jg_ba = pre_->jac(P::kGamma, P::kBa), jg_bg = pre_->jac(P::kGamma, P::kBg);
  const Vec3 alpha_t = pre_->alpha_thrust() + jat_bg * dbg;
  const Vec3 beta_t = pre_->beta_thrust() + jbt_bg * dbg;
  const Vec3 gamma = pre_->gamma() + jg_ba * dba + jg_bg * dbg;
  const Mat3 &a0 = pre_->drag_alpha0(), &a1 = pre_->drag_alpha1();
  const Mat3 &b0 = pre_->drag_beta0(), &b1 = pre_->drag_beta1();

  const Vec3 ui = riT * vi, uj = riT * vj, fb = riT * fj;
  const Vec3 ya = riT * (pj - pi - vi * dt + 0.5 * kG * dt * dt - 0.5 * fj * dt * dt);
  const Vec3 yb = riT * (vj - vi + kG * dt - fj * dt);
  const Vec3 drag_a = a0 * ui + a1 * uj, drag_b = b0 * ui + b1 * uj;
  Eigen::Matrix<double, 9, 1> r;
  r.segment<3>(0) = ya - alpha_t + drag_a;
  r.segment<3>(3) = yb - beta_t + drag_b;
  r.segment<3>(6) = fb - (gamma + drag_b) / dt;
  Eigen::Map<Eigen::Matrix<double, 9, 1>> out(residual);
  out = sqrt_info_ * r;

  if (jacobians) {
    // d(R_i^T u)/dtheta_i (right) = [R_i^T u]x.
    const Mat3 dda = a0 * skew(ui) + a1 * skew(uj), ddb = b0 * skew(ui) + b1 * skew(uj);
    if (jacobians[0]) {
      JacMap<9> j(jacobians[0]);
      Eigen::Matrix<double, 9, kTangent> a = Eigen::Matrix<double, 9, kTangent>::Zero();
      a.block<3, 3>(0, kDp) = -riT;
      a.block<3, 3>(0, kDq) = skew(ya) + dda;
      a.block<3, 3>(0, kDv) = -riT * dt + a0 * riT;
      a.block<3, 3>(0, kDbg) = -jat_bg;
      a.block<3, 3>(3, kDq) = skew(yb) + ddb;
      a.block<3, 3>(3, kDv) = -riT + b0 * riT;
      a.block<3, 3>(3, kDbg) = -jbt_bg;
      a.block<3, 3>(6, kDq) = skew(fb) - ddb / dt;
      a.block<3, 3>(6, kDv) = -b0 * riT / dt;
      a.block<3, 3>(6, kDba) = -jg_ba / dt;
      a.block<3, 3>(6, kDbg) = -jg_bg / dt;
      to_left(&a, ri);
      j = sqrt_info_ * a;
    }
    if (jacobians[1]) {
      JacMap<9> j(jacobians[1]);
      Eigen::Matrix<double, 9, kTangent> a = Eigen::Matrix<double, 9, kTangent>::Zero();
      a.block<3, 3>(0, kDp) = riT;
      a.block<3, 3>(0, kDv) = a1 * riT;
      a.block<3, 3>(0, kDf) = -0.5 * dt * dt * riT;
      a.block<3, 3>(3, kDv) = riT + b1 * riT;
      a.block<3, 3>(3, kDf) = -dt * riT;
      a.block<3, 3>(6, kDv) = -b1 * riT / dt;
      a.block<3, 3>(6, kDf) = riT;
      j = sqrt_info_ * a;
    }
  }
  return out.allFinite();
}

// ---------------------------------------------------------------- pose

PoseFactor::PoseFactor(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation,
                       double position_sigma, double attitude_sigma)
    : p_(position),
      q_inv_(orientation.normalized().conjugate()),
      wp_(1.0 / position_sigma),
      wq_(1.0 / attitude_sigma) {}

bool PoseFactor::evaluate(const double* const* x, double* residual, double* const* jacobians) const {
  const Eigen::Quaterniond q = quat(x[0]);
  const Vec3 rq = quat_log(q_inv_ * q);
  Eigen::Map<Eigen::Matrix<double, 6, 1>> r(residual);
  r.head<3>() = wp_ * (vec(x[0], kP) - p_);
  r.tail<3>() = wq_ * rq;
  if (jacobians && jacobians[0]) {
    JacMap<6> j(jacobians[0]);
    j.setZero();
    j.block<3, 3>(0, kDp) = wp_ * Mat3::Identity();
    j.block<3, 3>(3, kDq) = wq_ * so3_right_jacobian_inv(rq) * q.toRotationMatrix().transpose();
  }
  return r.allFinite();
}

// ---------------------------------------------------------------- force random walk

ForceWalkFactor::ForceWalkFactor(double dt, double sigma_rate, double huber)
    : w_(1.0 / (sigma_rate * std::sqrt(dt))),
      loss_(huber > 0 ? std::make_unique<ceres::HuberLoss>(huber) : nullptr) {}

bool ForceWalkFactor::evaluate(const double* const* x, double* residual,
                               double* const* jacobians) const {
  Eigen::Map<Vec3> r(residual);
  r = w_ * (vec(x[1], kF) - vec(x[0], kF));
  if (jacobians) {
    for (int k = 0; k < 2; ++k) {
      if (!jacobians[k]) continue;
      JacMap<3> j(jacobians[k]);
      j.setZero();
      j.block<3, 3>(0, kDf) = (k == 0 ? -w_ : w_) * Mat3::Identity();
    }
  }
  return r.allFinite();
}

// ---------------------------------------------------------------- prior

PriorFactor::PriorFactor(const KeyframeState& x_lin, const Eigen::MatrixXd& jacobian,
                         const Eigen::VectorXd& r0)
    : x_lin_(x_lin), j_(jacobian), r0_(r0) {
  if (j_.cols() != kTangent || j_.rows() != r0_.size()) {
    std::fprintf(stderr, "PriorFactor: inconsistent sizes\n");
    std::abort();
  }
}

std::unique_ptr<PriorFactor> PriorFactor::diagonal(const KeyframeState& x_lin,
                                                   const Eigen::Matrix<double, 18, 1>& sigma) {
  const Eigen::MatrixXd j = sigma.cwiseInverse().asDiagonal();
  return std::make_unique<PriorFactor>(x_lin, j, Eigen::VectorXd::Zero(kTangent));
}

bool PriorFactor::evaluate(const double* const* x, double* residual, double* const* jacobians) const {
  const Eigen::Matrix<double, kTangent, 1> d = state_minus(x[0], x_lin_.x.data());
  Eigen::Map<Eigen::VectorXd> r(residual, r0_.size());
  r = r0_ + j_ * d;
  if (jacobians && jacobians[0]) {
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, kTangent, Eigen::RowMajor>> j(
        jacobians[0], r0_.size(), kTangent);
    j = j_;
    // d Log(Exp(e) R R_lin^T) / de = Jl^-1(Log(R R_lin^T)).
    j.middleCols<3>(kDq) = j_.middleCols<3>(kDq) * so3_left_jacobian_inv(d.segment<3>(kDq));
  }
  return r.allFinite();
}

// ---------------------------------------------------------------- Ceres adapter

FactorCostFunction::FactorCostFunction(const Factor* factor) : factor_(factor) {
  set_num_residuals(factor->residual_size());
  for (int k = 0; k < factor->num_keyframes(); ++k) mutable_parameter_block_sizes()->push_back(kAmbient);
}

bool FactorCostFunction::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const int n = factor_->num_keyframes(), m = factor_->residual_size();
  if (!jacobians) return factor_->evaluate(parameters, residuals, nullptr);
  double tangent[2][64 * kTangent];  // residual sizes are <= 64 (priors: 18)
  double* tj[2] = {nullptr, nullptr};
  for (int k = 0; k < n; ++k)
    if (jacobians[k]) tj[k] = tangent[k];
  if (!factor_->evaluate(parameters, residuals, tj)) return false;
  static const ceres::EigenQuaternionManifold qm;
  for (int k = 0; k < n; ++k) {
    if (!jacobians[k]) continue;
    Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, kTangent, Eigen::RowMajor>> t(tj[k], m, kTangent);
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, kAmbient, Eigen::RowMajor>> a(jacobians[k], m, kAmbient);
    Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus;
    qm.PlusJacobian(parameters[k] + kQ, plus.data());
    // Ceres' tangent is half the rotation vector (Plus = [cos|d|, sin|d| d/|d|] * q), ours
    // the whole one: d q / d theta = PlusJacobian / 2, whose pseudo-inverse is 2 pinv(P).
    const Eigen::Matrix<double, 3, 4> pinv =
        2.0 * (plus.transpose() * plus).inverse() * plus.transpose();
    a.middleCols<3>(kP) = t.middleCols<3>(kDp);
    a.middleCols<4>(kQ) = t.middleCols<3>(kDq) * pinv;
    a.middleCols<12>(kV) = t.middleCols<12>(kDv);
  }
  return true;
}

std::unique_ptr<ceres::Manifold> make_state_manifold() {
  return std::make_unique<ceres::ProductManifold<ceres::EuclideanManifold<3>,
                                                 ceres::EigenQuaternionManifold,
                                                 ceres::EuclideanManifold<12>>>(
      ceres::EuclideanManifold<3>{}, ceres::EigenQuaternionManifold{},
      ceres::EuclideanManifold<12>{});
}

}  // namespace gust::force_estimator

// Factors of the sliding window. Each evaluates a whitened residual and its Jacobians with
// respect to the 18-D tangent of each keyframe it touches (layout in types.hpp), so the
// same code serves Ceres (through FactorCostFunction, which maps them to the ambient
// parameterisation) and the estimator's own linearisation (marginalisation, covariance).
// Every input, biases included, is an explicit state argument: nothing is handed between
// factors on the side.
//
//   ImuFactor (15)       preintegrated IMU between keyframes i, j (VINS / Forster form),
//                        first-order bias correction at b_{a,i}, b_{g,i}; bias random walk.
//   DynamicsFactor (9)   thrust preintegration between i, j (VID-Fusion form), body frame i:
//     e_alpha = R_i^T (p_j - p_i - v_i dt + g dt^2/2 - F_j dt^2/2) - alpha_T + drag_alpha
//     e_beta  = R_i^T (v_j - v_i + g dt - F_j dt)                  - beta_T  + drag_beta
//     e_F     = R_i^T F_j - (gamma + drag_beta) / dt
//     whitened by the propagated covariance of (alpha_T, beta_T, gamma / dt): e_F is a
//     *mean* over the interval, so its covariance is Cov(gamma) / dt^2.
//   PoseFactor (6)       [p - p_m; Log(q_m^-1 q)] / sigma.
//   ForceWalkFactor (3)  (F_j - F_i) / (q sqrt(dt)), optionally robustified (Huber).
//   PriorFactor (n)      r0 + J (x (-) x_lin) on one keyframe: the marginalisation prior.
#pragma once

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>

#include <Eigen/Core>
#include <memory>

#include "gust/force_estimator/preintegration.hpp"
#include "gust/force_estimator/types.hpp"

namespace gust::force_estimator {

class Factor {
 public:
  virtual ~Factor() = default;
  virtual int residual_size() const = 0;
  // 1: keyframe j only; 2: keyframes i = j - 1 and j.
  virtual int num_keyframes() const = 0;
  // x[k]: ambient state of keyframe k (19). jacobians: null, or per keyframe a row-major
  // residual_size x 18 buffer (an entry may be null). Returns false on non-finite output.
  virtual bool evaluate(const double* const* x, double* residual, double* const* jacobians) const = 0;
  // Robust loss (owned by the factor), or null for a plain squared norm.
  virtual ceres::LossFunction* loss() const { return nullptr; }
};

class ImuFactor final : public Factor {
 public:
  // Keeps a pointer: `pre` must outlive the factor and may be re-integrated.
  explicit ImuFactor(const Preintegration* pre);
  int residual_size() const override { return 15; }
  int num_keyframes() const override { return 2; }
  bool evaluate(const double* const* x, double* residual, double* const* jacobians) const override;
  // Refreshes the whitening after the preintegration was re-integrated.
  void update_weight();

 private:
  const Preintegration* pre_;
  Eigen::Matrix<double, 15, 15> sqrt_info_;
};

class DynamicsFactor final : public Factor {
 public:
  explicit DynamicsFactor(const Preintegration* pre);  // pre->has_thrust() must be true
  int residual_size() const override { return 9; }
  int num_keyframes() const override { return 2; }
  bool evaluate(const double* const* x, double* residual, double* const* jacobians) const override;
  void update_weight();

 private:
  const Preintegration* pre_;
  Eigen::Matrix<double, 9, 9> sqrt_info_;
};

class PoseFactor final : public Factor {
 public:
  PoseFactor(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation,
             double position_sigma, double attitude_sigma);
  int residual_size() const override { return 6; }
  int num_keyframes() const override { return 1; }
  bool evaluate(const double* const* x, double* residual, double* const* jacobians) const override;

 private:
  Eigen::Vector3d p_;
  Eigen::Quaterniond q_inv_;
  double wp_, wq_;
};

class ForceWalkFactor final : public Factor {
 public:
  // sigma_rate: m/s^2/sqrt(s); huber: threshold on the whitened norm, 0 for none.
  ForceWalkFactor(double dt, double sigma_rate, double huber);
  int residual_size() const override { return 3; }
  int num_keyframes() const override { return 2; }
  bool evaluate(const double* const* x, double* residual, double* const* jacobians) const override;
  ceres::LossFunction* loss() const override { return loss_.get(); }

 private:
  double w_;
  std::unique_ptr<ceres::LossFunction> loss_;
};

class PriorFactor final : public Factor {
 public:
  // r(x) = r0 + J (x (-) x_lin); J is n x 18.
  PriorFactor(const KeyframeState& x_lin, const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& r0);
  // The initial prior: diag(1/sigma) around x_lin (sigma: 18 tangent sigmas).
  static std::unique_ptr<PriorFactor> diagonal(const KeyframeState& x_lin,
                                               const Eigen::Matrix<double, 18, 1>& sigma);
  int residual_size() const override { return static_cast<int>(r0_.size()); }
  int num_keyframes() const override { return 1; }
  bool evaluate(const double* const* x, double* residual, double* const* jacobians) const override;

 private:
  KeyframeState x_lin_;
  Eigen::MatrixXd j_;
  Eigen::VectorXd r0_;
};

// Ceres adapter: parameter blocks are the factor's keyframe states (19 each, with
// state_manifold()); tangent Jacobians are mapped to ambient ones through the
// pseudo-inverse of the quaternion's PlusJacobian, so J_ambient * PlusJacobian = J_tangent.
class FactorCostFunction final : public ceres::CostFunction {
 public:
  explicit FactorCostFunction(const Factor* factor);  // not owned
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  const Factor* factor_;
};

// The keyframe-state manifold: R^3 x EigenQuaternion x R^12 (Ceres' own manifolds).
std::unique_ptr<ceres::Manifold> make_state_manifold();

// Whitening of a covariance: U with U^T U = cov^-1 (symmetric eigen-decomposition, tiny
// eigenvalues floored at `floor` * largest so a near-singular block stays finite).
Eigen::MatrixXd sqrt_information(const Eigen::MatrixXd& cov, double floor = 1e-12);

}  // namespace gust::force_estimator

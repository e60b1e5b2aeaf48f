// Joint IMU and dynamics (thrust) preintegration over one keyframe interval (t0, t1].
//
// Between keyframes i and j, in the body frame of i (R_k = R_i^T R(t_k), a = f - b_a):
//   IMU:       alpha = double integral R_k a,  beta = integral R_k a,  dR = prod Exp((w - b_g) dt)
//   dynamics:  alpha_T = double integral R_k T e_z,  beta_T = integral R_k T e_z
//              gamma   = integral R_k (a - T e_z)        (= R_i^T F dt + drag, see factors.hpp)
//   drag:      M_k = R_k D R_k^T (D = diag(k_d, k_d, 0)) weighted by (1 - s) and s, s = tau / dt,
//              because the body velocity is approximated by interpolating v_i and v_j:
//              drag_beta = B0 R_i^T v_i + B1 R_i^T v_j, drag_alpha = A0 R_i^T v_i + A1 R_i^T v_j.
// The samples are linearly interpolated; each step between consecutive sample stamps uses
// the step mean of the accelerometer and gyro and the thrust at the step middle, the
// accelerometer rotated by the mid-step attitude.
//
// One error state of 24: [alpha, theta, beta, b_a, b_g, alpha_T, beta_T, gamma] (theta a
// right perturbation of dR) with noise [n_a, n_g, n_ba, n_bg, n_T(3, body)], propagated to
// the covariance and to the first-order Jacobians with respect to the biases. The IMU
// factor uses the first 15, the dynamics factor the last 9 (with the theta coupling
// already folded into their covariance).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "gust/core/time.hpp"
#include "gust/force_estimator/types.hpp"

namespace gust::force_estimator {

struct ThrustSample {
  TimeNs stamp = 0;
  double thrust = 0.0;  // m/s^2, sum k_f w^2 / m
};

// Variances per unit time (density^2) of each noise, SI units.
struct PreintegrationNoise {
  double accel = 0.0;       // (m/s^2)^2 s
  double gyro = 0.0;        // (rad/s)^2 s
  double accel_walk = 0.0;  // (m/s^3)^2 s (random walk: per second)
  double gyro_walk = 0.0;
  Eigen::Vector3d thrust = Eigen::Vector3d::Zero();  // (m/s^2)^2 s, body x, y, z
};

class Preintegration {
 public:
  using Mat24 = Eigen::Matrix<double, 24, 24>;
  using Mat24x6 = Eigen::Matrix<double, 24, 6>;
  enum : int { kAlpha = 0, kTheta = 3, kBeta = 6, kBa = 9, kBg = 12, kAlphaT = 15, kBetaT = 18, kGamma = 21 };

  // imu: sorted, first stamp <= t0, last >= t1 (it aborts otherwise: the caller checks).
  // thrust: sorted samples (may be empty: no dynamics part). drag: k_d in 1/s.
  Preintegration(TimeNs t0, TimeNs t1, std::vector<ImuMeasurement> imu,
                 std::vector<ThrustSample> thrust, double drag, const PreintegrationNoise& noise);

  // (Re)integrates at the given bias linearisation point.
  void integrate(const Eigen::Vector3d& ba_lin, const Eigen::Vector3d& bg_lin);

  TimeNs t0() const { return t0_; }
  TimeNs t1() const { return t1_; }
  double dt() const { return dt_; }
  bool has_thrust() const { return !thrust_.empty(); }
  const Eigen::Vector3d& ba_lin() const { return ba_lin_; }
  const Eigen::Vector3d& bg_lin() const { return bg_lin_; }

  const Eigen::Vector3d& alpha() const { return alpha_; }
  const Eigen::Vector3d& beta() const { return beta_; }
  const Eigen::Quaterniond& delta_q() const { return dq_; }
  const Eigen::Vector3d& alpha_thrust() const { return alpha_t_; }
  const Eigen::Vector3d& beta_thrust() const { return beta_t_; }
  const Eigen::Vector3d& gamma() const { return gamma_; }
  const Eigen::Matrix3d& drag_alpha0() const { return a0_; }
  const Eigen::Matrix3d& drag_alpha1() const { return a1_; }
  const Eigen::Matrix3d& drag_beta0() const { return b0_; }
  const Eigen::Matrix3d& drag_beta1() const { return b1_; }
  // d(error state) / d(b_a, b_g) at the linearisation point: 24 x 6.
  const Mat24x6& bias_jacobian() const { return jb_; }
  Eigen::Matrix3d jac(int row, int bias_col) const {
    return jb_.block<3, 3>(row, bias_col == kBa ? 0 : 3);
  }
  const Mat24& covariance() const { return cov_; }

  const std::vector<ImuMeasurement>& imu() const { return imu_; }
  const std::vector<ThrustSample>& thrust() const { return thrust_; }

 private:
  TimeNs t0_, t1_;
  double dt_;
  std::vector<ImuMeasurement> imu_;
  std::vector<ThrustSample> thrust_;
  double drag_;
  PreintegrationNoise noise_;

  Eigen::Vector3d ba_lin_ = Eigen::Vector3d::Zero(), bg_lin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d alpha_, beta_, alpha_t_, beta_t_, gamma_;
  Eigen::Quaterniond dq_;
  Eigen::Matrix3d a0_, a1_, b0_, b1_;
  Mat24x6 jb_;
  Mat24 cov_;
};

// Linear interpolation of a sorted sample list at t (clamped to the ends).
Eigen::Vector3d interpolate_accel(const std::vector<ImuMeasurement>& s, TimeNs t);
Eigen::Vector3d interpolate_gyro(const std::vector<ImuMeasurement>& s, TimeNs t);
double interpolate_thrust(const std::vector<ThrustSample>& s, TimeNs t);

}  // namespace gust::force_estimator

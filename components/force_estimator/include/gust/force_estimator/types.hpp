// Inputs, outputs and the keyframe state of the force estimator. Frames and units follow
// docs/architecture.md: world z up, gravity -z, quaternions body -> world, SI units,
// stamps in integer ns. The force F is mass-normalised (m/s^2) in the WORLD frame.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>

#include "gust/core/time.hpp"

namespace gust::force_estimator {

struct ImuMeasurement {
  TimeNs stamp = 0;
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // m/s^2, body specific force (+g on z at hover)
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // rad/s, body
};

struct RotorSpeedMeasurement {
  TimeNs stamp = 0;
  Eigen::Vector4d speeds = Eigen::Vector4d::Zero();  // rad/s, >= 0
};

struct PoseMeasurement {
  TimeNs stamp = 0;                                                  // capture time
  Eigen::Vector3d position = Eigen::Vector3d::Zero();                // m, world
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();   // body -> world
  double position_sigma = 0.0;  // m per axis; <= 0 or non-finite: the configured value
  double attitude_sigma = 0.0;  // rad per axis (body-frame small angle); idem
};

enum class EstimateStatus {
  kInitializing,  // fewer keyframes than validity.min_keyframes since (re)initialisation
  kOk,            // newest keyframe has a pose: full inertial-dynamics-pose solution
  kDegraded,      // pose stream lost: IMU + dynamics only, covariance growing
  kInvalid,       // solver failure or non-finite state
};
const char* to_string(EstimateStatus s);

// Per keyframe: the newest window state after its solve.
struct ForceEstimate {
  TimeNs stamp = 0;                                   // keyframe time
  Eigen::Vector3d force = Eigen::Vector3d::Zero();    // m/s^2, world, mean over the interval before `stamp`
  Eigen::Vector3d force_sigma = Eigen::Vector3d::Zero();  // m/s^2, 1-sigma per world axis
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();   // m/s^2, body
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();    // rad/s, body
  Eigen::Vector3d accel_bias_sigma = Eigen::Vector3d::Zero();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();     // m, world
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();     // m/s, world
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d position_sigma = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_sigma = Eigen::Vector3d::Zero();
  EstimateStatus status = EstimateStatus::kInitializing;
  bool valid = false;      // usable by the planner: status kOk/kDegraded and sigma in bound
  bool has_pose = false;   // this keyframe carries a pose measurement
  int window_size = 0;
  double solve_ms = 0.0;   // ms, wall time of this keyframe's whole update
};

// State propagated at IMU rate from the newest window keyframe.
struct OdometryEstimate {
  TimeNs stamp = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // rad/s, body, bias corrected
  Eigen::Vector3d position_sigma = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_sigma = Eigen::Vector3d::Zero();
  EstimateStatus status = EstimateStatus::kInitializing;
};

// Samples rejected at the input, per stream and reason.
struct DropCounters {
  int64_t imu_nonfinite = 0, imu_out_of_order = 0, imu_duplicate = 0;
  int64_t rotor_invalid = 0, rotor_out_of_order = 0, rotor_duplicate = 0;
  int64_t pose_invalid = 0, pose_out_of_order = 0, pose_duplicate = 0;
  int64_t pose_late = 0;       // older than the newest keyframe (e.g. after pose-less ones)
  int64_t pose_too_close = 0;  // within window.min_keyframe_interval_s of the newest keyframe
  int64_t total() const {
    return imu_nonfinite + imu_out_of_order + imu_duplicate + rotor_invalid + rotor_out_of_order +
           rotor_duplicate + pose_invalid + pose_out_of_order + pose_duplicate + pose_late +
           pose_too_close;
  }
};

// Keyframe state as one Ceres parameter block (ambient 19, tangent 18):
//   ambient [p(3) | q(4, Eigen x y z w) | v(3) | b_a(3) | b_g(3) | F(3)]
//   tangent [dp(3) | dtheta(3, world-frame / left, as ceres::EigenQuaternionManifold) |
//            dv | db_a | db_g | dF]
namespace layout {
constexpr int kAmbient = 19, kTangent = 18;
constexpr int kP = 0, kQ = 3, kV = 7, kBa = 10, kBg = 13, kF = 16;            // ambient offsets
constexpr int kDp = 0, kDq = 3, kDv = 6, kDba = 9, kDbg = 12, kDf = 15;       // tangent offsets
}  // namespace layout

struct KeyframeState {
  std::array<double, layout::kAmbient> x{};  // see layout
  Eigen::Map<Eigen::Vector3d> p() { return Eigen::Map<Eigen::Vector3d>(x.data() + layout::kP); }
  Eigen::Map<Eigen::Quaterniond> q() { return Eigen::Map<Eigen::Quaterniond>(x.data() + layout::kQ); }
  Eigen::Map<Eigen::Vector3d> v() { return Eigen::Map<Eigen::Vector3d>(x.data() + layout::kV); }
  Eigen::Map<Eigen::Vector3d> ba() { return Eigen::Map<Eigen::Vector3d>(x.data() + layout::kBa); }
  Eigen::Map<Eigen::Vector3d> bg() { return Eigen::Map<Eigen::Vector3d>(x.data() + layout::kBg); }
  Eigen::Map<Eigen::Vector3d> f() { return Eigen::Map<Eigen::Vector3d>(x.data() + layout::kF); }
  Eigen::Vector3d p() const { return Eigen::Vector3d(x.data() + layout::kP); }
  Eigen::Quaterniond q() const { return Eigen::Quaterniond(x.data() + layout::kQ); }
  Eigen::Vector3d v() const { return Eigen::Vector3d(x.data() + layout::kV); }
  Eigen::Vector3d ba() const { return Eigen::Vector3d(x.data() + layout::kBa); }
  Eigen::Vector3d bg() const { return Eigen::Vector3d(x.data() + layout::kBg); }
  Eigen::Vector3d f() const { return Eigen::Vector3d(x.data() + layout::kF); }
};

// x (+) delta and y (-) x in the tangent convention above (q: Exp(dtheta) * q).
void state_plus(const double* x, const double* delta, double* x_plus_delta);
Eigen::Matrix<double, layout::kTangent, 1> state_minus(const double* y, const double* x);

}  // namespace gust::force_estimator

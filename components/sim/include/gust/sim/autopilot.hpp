// The vehicle's flight controller: a geometric tracking controller (Lee/Mellinger style)
// from a position/velocity/acceleration/yaw setpoint to rotor speed commands.
//
//   a_des  = a_ff + Kp e_p + Kv e_v  [+ drag compensation]  [- observer estimate]
//   f      = m (a_des + g e_z), tilt limited         -> z_des = f / |f|, T = f . (R e_z)
//   R_des  = [x_b y_b z_des] with yaw                 -> quaternion attitude error
//   w_cmd  = K_att * 2 sign(q_e.w) vec(q_e) + yaw_rate feedforward (body rates)
//   tau    = J K_rate (w_cmd - w) + w x J w           -> mixer (yaw authority dropped first
//                                                        when rotors saturate) -> rotor speeds
// It uses the true state (standing in for a well-tuned onboard estimator) and the
// *nominal* vehicle parameters: it does not know the payload mass nor any force.
// The setpoint's attitude / body-rate / thrust fields of the bus message are not used:
// the NMPC's acceleration feedforward carries the same information.
//
// Modes are commanded, never timed out here (setpoint loss is the vehicle's SetpointGuard
// business, gust/sim/setpoint_guard.hpp): before the first setpoint it holds the start
// pose; accept() tracks the setpoint (the reference is extrapolated from its stamp with
// v and a, by at most max_extrapolation_s, then stays there); hold(t) brakes to a stop at
// the reference of time t and holds it; land(t) descends from there at land_speed_mps
// until the simulator reports touchdown (set_landed()), then idles the motors. A setpoint
// accepted while holding or landing resumes tracking; a landed vehicle stays down.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gust/core/time.hpp"
#include "gust/sim/quadrotor.hpp"

namespace gust::sim {

// What the vehicle should do at `stamp` (world frame).
struct Setpoint {
  TimeNs stamp = 0;                                        // ns, time the setpoint is for
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // m/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // m/s^2, excluding gravity
  double yaw = 0.0;                                        // rad
  double yaw_rate = 0.0;                                   // rad/s
};

struct AutopilotParams {
  Eigen::Vector3d kp{6.0, 6.0, 8.0};           // 1/s^2, position gain per world axis
  Eigen::Vector3d kv{4.0, 4.0, 5.0};           // 1/s, velocity gain
  Eigen::Vector3d k_attitude{8.0, 8.0, 3.0};   // 1/s, attitude error -> body rate
  Eigen::Vector3d k_rate{20.0, 20.0, 8.0};     // 1/s, rate error -> angular acceleration
  double max_tilt_deg = 40.0;                  // tilt limit of the thrust vector
  double max_body_rate = 6.0;                  // rad/s, rate command limit per axis
  bool drag_compensation = true;               // add +k_d R D R^T v to a_des (known model)
  // Disturbance observer (the "robust controller" baseline): estimate the external
  // acceleration as the low-passed residual between the measured acceleration (velocity
  // differences) and the model's (thrust from rotor speeds, gravity, drag), subtract it.
  bool observer = false;
  double observer_time_constant_s = 0.15;      // s, first-order low-pass
  double observer_limit = 10.0;                // m/s^2, per-axis clamp on the estimate
  double max_extrapolation_s = 0.2;            // s, a setpoint's reference runs on this long at most
  double land_speed_mps = 0.5;                 // m/s, descent rate when landing
};

enum class AutopilotMode { kHoldStart, kTracking, kHold, kLanding, kLanded };
const char* to_string(AutopilotMode m);

struct Reference {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  double yaw_rate = 0.0;
};

struct AutopilotOutput {
  Eigen::Vector4d rotor_speed_cmd = Eigen::Vector4d::Zero();  // rad/s
  // World commanded acceleration excluding gravity: R_des e_z T_cmd / m - g e_z (the
  // paper's a_cmd; ~0 at hover).
  Eigen::Vector3d accel_cmd = Eigen::Vector3d::Zero();
  double thrust_cmd_n = 0.0;                                 // N, collective, before mixing
  Eigen::Quaterniond attitude_des = Eigen::Quaterniond::Identity();
  Eigen::Vector3d rate_cmd = Eigen::Vector3d::Zero();        // rad/s, body
  Eigen::Vector3d disturbance = Eigen::Vector3d::Zero();     // m/s^2, observer estimate
  Reference reference;
  AutopilotMode mode = AutopilotMode::kHoldStart;
};

class Autopilot {
 public:
  // Throws std::invalid_argument on non-positive gains/time constants.
  Autopilot(const AutopilotParams& params, const VehicleParams& vehicle,
            const Eigen::Vector3d& start_position, double start_yaw);

  // A setpoint that has been received at receive_time (<= the next update's t): track it.
  void accept(const Setpoint& sp, TimeNs receive_time);
  // Failsafe commands at time t (<= the next update's t): hold the reference of time t
  // (zero velocity), or descend from the held position (from the reference of t when not
  // holding). Ignored once landed.
  void hold(TimeNs t);
  void land(TimeNs t);
  // Touchdown reported by the simulator while landing: motors idle from then on.
  void set_landed();

  // One control update at time t for state x (dt: time since the previous update, s).
  AutopilotOutput update(const QuadrotorState& x, TimeNs t, double dt);

  AutopilotMode mode() const { return mode_; }
  // Reference at time t in the current mode (no side effects).
  Reference reference(TimeNs t) const;

 private:
  Eigen::Vector4d mix(double thrust, const Eigen::Vector3d& torque) const;
  Eigen::Vector3d model_accel(const QuadrotorState& x) const;

  AutopilotParams params_;
  VehicleParams vehicle_;
  Eigen::Matrix4d allocation_inv_;
  Eigen::Matrix3d inertia_;
  Reference start_;
  AutopilotMode mode_ = AutopilotMode::kHoldStart;
  Setpoint last_;
  Reference hold_;        // kHold / kLanding: the held reference
  TimeNs land_start_ = 0; // kLanding: when the descent began
  // Observer memory.
  bool obs_init_ = false;
  Eigen::Vector3d prev_v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d prev_model_accel_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d disturbance_ = Eigen::Vector3d::Zero();
};

}  // namespace gust::sim

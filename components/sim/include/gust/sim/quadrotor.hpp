// Rigid-body quadrotor with four first-order-lag rotors, integrated with RK4.
//
// Frames: world z up, gravity -z; body x forward, y left, z up (thrust along +z).
// State: p, v (world), q (body -> world, w-x-y-z Hamilton), omega (body), rotor speeds.
//   p' = v
//   v' = R e_z sum(k_f w_i^2) / M - g e_z - R diag(k_d, k_d, 0) R^T v + f_ext(p, t)
//   q' = 1/2 q (x) [0, omega]
//   omega' = J^-1 (tau - omega x J omega)
//   w_i' = (w_cmd,i - w_i) / tau_m   (tau_m = up or down constant by the sign)
// M = vehicle mass + payload mass (payload as a point mass at the centre: J unchanged).
// Rotor drag is an acceleration (k_d in 1/s, as identified in REFERENCE.md), so it does
// not scale with the payload. Rotor gyroscopic and inflow effects are not modelled.
//
// Rotors, X configuration, arm length L at 45 deg from body x:
//   0: front-left (+x, +y) CCW    1: rear-left  (-x, +y) CW
//   2: rear-right (-x, -y) CCW    3: front-right (+x, -y) CW
// A CCW rotor (spinning about +z) puts a reaction torque -k_m w^2 on the body about z.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gust/core/math.hpp"

namespace gust::sim {

// Defaults: the RotorS "hummingbird" of the released simulation (REFERENCE.md).
struct VehicleParams {
  double mass_kg = 0.745;                               // nominal (no payload)
  double arm_length_m = 0.17;                           // centre to rotor axis
  Eigen::Vector3d inertia_kgm2{0.007, 0.007, 0.012};    // diagonal, body frame
  double thrust_coefficient = 8.54858e-6;               // k_f, N / (rad/s)^2
  double moment_constant_m = 0.016;                     // k_m / k_f, m
  double motor_time_constant_up_s = 0.0125;             // speeding up
  double motor_time_constant_down_s = 0.025;            // slowing down
  double rotor_speed_min = 0.0;                         // rad/s (idle)
  double rotor_speed_max = 838.0;                       // rad/s
  double drag_coefficient = 0.33;                       // k_d, 1/s
  // Body ellipsoid for collisions and clearance (REFERENCE.md's real vehicle; the
  // hummingbird's prop tips reach ~0.27 m, set ellipsoid_radius_m to be strict).
  double ellipsoid_radius_m = 0.22;                     // r, in the body xy plane
  double ellipsoid_half_height_m = 0.13;                // h, along body z
};

struct QuadrotorState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();              // m, world
  Eigen::Vector3d v = Eigen::Vector3d::Zero();              // m/s, world
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();    // body -> world
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();          // rad/s, body
  Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();   // rad/s
};

// [collective thrust N; torque N m (body)] = A * [k_f w_i^2], rotor order as above.
Eigen::Matrix4d allocation_matrix(const VehicleParams& params);
// Rotor positions (body, m) and spin directions (+1 CCW, -1 CW).
Eigen::Vector3d rotor_position(const VehicleParams& params, int i);
int rotor_direction(int i);

class Quadrotor {
 public:
  Quadrotor(const VehicleParams& params, double payload_mass_kg);

  const VehicleParams& params() const { return params_; }
  double total_mass() const { return total_mass_; }

  // World acceleration of state x under the external (mass-normalised) force f_ext.
  Eigen::Vector3d acceleration(const QuadrotorState& x, const Eigen::Vector3d& f_ext) const;
  // Collective thrust (N) of rotor speeds w.
  double thrust(const Eigen::Vector4d& w) const;

  // One RK4 step of dt seconds with the rotor command held. force(p, tau) returns the
  // external force at position p and time offset tau in [0, dt] from the step start.
  // Commands are clamped to the speed limits; q is renormalised.
  template <class ForceFn>
  void step(QuadrotorState* x, const Eigen::Vector4d& rotor_cmd, double dt,
            const ForceFn& force) const;

 private:
  using Vec17 = Eigen::Matrix<double, 17, 1>;
  Vec17 pack(const QuadrotorState& x) const;
  QuadrotorState unpack(const Vec17& s) const;
  Vec17 derivative(const Vec17& s, const Eigen::Vector4d& cmd, const Eigen::Vector3d& f_ext) const;

  VehicleParams params_;
  double total_mass_;
  Eigen::Matrix4d allocation_;
  Eigen::Matrix3d inertia_, inertia_inv_;
};

template <class ForceFn>
void Quadrotor::step(QuadrotorState* x, const Eigen::Vector4d& rotor_cmd, double dt,
                     const ForceFn& force) const {
  const Eigen::Vector4d cmd =
      rotor_cmd.cwiseMax(params_.rotor_speed_min).cwiseMin(params_.rotor_speed_max);
  const Vec17 s0 = pack(*x);
  auto pos = [](const Vec17& s) -> Eigen::Vector3d { return s.head<3>(); };
  const Vec17 k1 = derivative(s0, cmd, force(pos(s0), 0.0));
  const Vec17 s1 = s0 + 0.5 * dt * k1;
  const Vec17 k2 = derivative(s1, cmd, force(pos(s1), 0.5 * dt));
  const Vec17 s2 = s0 + 0.5 * dt * k2;
  const Vec17 k3 = derivative(s2, cmd, force(pos(s2), 0.5 * dt));
  const Vec17 s3 = s0 + dt * k3;
  const Vec17 k4 = derivative(s3, cmd, force(pos(s3), dt));
  *x = unpack(s0 + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4));
}

}  // namespace gust::sim

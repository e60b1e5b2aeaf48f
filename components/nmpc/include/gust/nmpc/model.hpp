// Quadrotor model of the NMPC and the FRS (REFERENCE.md §Vehicle model):
//   x = [p(3), v(3), roll, pitch, yaw] (9),  u = [roll_rate, pitch_rate, yaw_rate, T] (4)
//   p' = v
//   v' = T r3 - kd (I - r3 r3^T) v + b_ext - g e3,   r3 = R e3, R = Rz(yaw) Ry(pitch) Rx(roll)
//   euler' = [u0, u1, u2]
// T is the *mass-normalised* collective thrust (m/s^2) along body z, b_ext the nominal
// mass-normalised external force (world frame). The drag is R diag(kd, kd, 0) R^T v
// = kd (I - r3 r3^T) v, applied with a minus sign (it opposes the body-horizontal
// velocity). Discretisation: one classic RK4 step of length ts per stage, with the exact
// sensitivities of that step (the RK4 stages differentiated analytically).
#pragma once

#include <Eigen/Core>

namespace gust::nmpc {

inline constexpr int kNx = 9;  // state size
inline constexpr int kNu = 4;  // input size
inline constexpr int kN = 20;  // horizon (stages 0..kN, inputs 0..kN-1)

using State = Eigen::Matrix<double, kNx, 1>;
using Input = Eigen::Matrix<double, kNu, 1>;
using MatA = Eigen::Matrix<double, kNx, kNx>;
using MatB = Eigen::Matrix<double, kNx, kNu>;

// Indices into State.
inline constexpr int kPos = 0;
inline constexpr int kVel = 3;
inline constexpr int kRoll = 6;
inline constexpr int kPitch = 7;
inline constexpr int kYaw = 8;
inline constexpr int kThrust = 3;  // index into Input

struct ModelParams {
  double drag = 0.33;   // 1/s, k_d of REFERENCE.md (identified on the real vehicle)
  double ts = 0.05;     // s, stage length
  double gravity = 9.81;
};

// Body z axis in world, R e3, and its derivatives with respect to roll, pitch, yaw.
Eigen::Vector3d body_z(double roll, double pitch, double yaw);

// Continuous dynamics f(x, u; b_ext).
State dynamics(const ModelParams& m, const State& x, const Input& u, const Eigen::Vector3d& b_ext);

// Continuous Jacobians df/dx, df/du at (x, u) (b_ext enters additively: df/db = [0; I; 0]).
void dynamics_jacobians(const ModelParams& m, const State& x, const Input& u, MatA* a, MatB* b);

// One RK4 step of length m.ts. When a and b are given they receive d x+/d x and d x+/d u,
// the exact derivatives of this discrete map.
State rk4_step(const ModelParams& m, const State& x, const Input& u, const Eigen::Vector3d& b_ext,
               MatA* a = nullptr, MatB* b = nullptr);

// Thrust that holds the vehicle still against gravity and b_ext (the input cost's origin).
double hover_thrust(const ModelParams& m, const Eigen::Vector3d& b_ext);

}  // namespace gust::nmpc

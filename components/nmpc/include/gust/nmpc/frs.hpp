// Forward reachable set of the tracking error under a bounded external force
// (REFERENCE.md §Forward reachable set), and the safe ellipsoids built from it.
//
// Around the nominal trajectory (the last NMPC solution) the error e = x - x_bar obeys
// e' = Gamma_k e + D w on stage k, Gamma_k = A_c + B_c K_k, with K_k the time-varying
// LQR gain of the discrete linearisation along that trajectory, D = [0; I3; 0] and
// |w|_inf <= w_m. Per stage and disturbance axis i the set reached from e = 0 is bounded
// by the ellipsoid with shape
//   W_i = ts w_m^2 * integral_0^ts e^{Gamma s} d_i d_i' e^{Gamma' s} ds
// (Cauchy-Schwarz on the support function). W_i and e^{Gamma ts} are computed together
// by a degree-10 Taylor series at h = ts / 2^j (||Gamma h||_1 <= 1/2; truncation
// < 1e-11 relative) and j doublings G(2h) = G(h) + E(h) G(h) E(h)', E(2h) = E(h)^2:
// no general expm or Lyapunov solve.
//
// Two propagations (FrsPropagation):
//  - kExact: the error set E_{k+1} = e^{Gamma ts} E_k e^{Gamma' ts} (+) W_1 (+) W_2 (+) W_3,
//    E_0 = r0^2 I9, (+) the trace-optimal outer Minkowski sum. A true outer bound.
//  - kAccumulator: the released code's Q0_{k+1} = Q0_k (+) Q_d,k kept before the map, the
//    stage ellipsoid [e^{Gamma ts}(Q0_k (+) Q_d,k) e^{Gamma' ts}]_pos. Kept for comparison:
//    tests/nmpc/frs_test.cpp shows it misses sampled error trajectories; kExact is the
//    default and the one the NMPC uses.
// The safe ellipsoid of stage k is Q_k = Q_ego,k (+) [E_k]_pos with
// Q_ego = R diag(r^2, r^2, h^2) R' at the nominal attitude.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "gust/nmpc/model.hpp"

namespace gust::nmpc {

using Mat3 = Eigen::Matrix3d;
using MatK = Eigen::Matrix<double, kNu, kNx>;

enum class FrsPropagation { kExact, kAccumulator };

struct FrsOptions {
  double disturbance_bound = 0.5;  // m/s^2, w_m: |w_ext|_inf bound (mass-normalised)
  double initial_radius = 0.06;    // m, E_0 = r0^2 I9 (state-estimate error)
  double body_radius = 0.22;       // m, r of Q_ego
  double body_half_height = 0.13;  // m, h of Q_ego
  FrsPropagation propagation = FrsPropagation::kExact;
  // LQR weights of the error feedback (diagonals).
  State lqr_state_weight = (State() << 20, 20, 20, 4, 4, 4, 1, 1, 1).finished();
  Input lqr_input_weight = (Input() << 1, 1, 1, 0.2).finished();
  // Riccati iterations at the last stage's linearisation before the horizon sweep, so the
  // late stages get (near) infinite-horizon gains instead of weak final-time ones.
  int terminal_iterations = 10;
};

struct SafeEllipsoids {
  std::array<Mat3, kN + 1> safe;       // Q_k = Q_ego (+) Q_ext, m^2
  std::array<Mat3, kN + 1> body;       // Q_ego,k at the nominal attitude, m^2
  std::array<Mat3, kN + 1> external;   // Q_ext,k: position part of the error set, m^2
  std::array<MatA, kN + 1> error_set;  // E_k (kExact) or Q0_k (kAccumulator), 9x9
  std::array<MatK, kN> gain;           // K_k
  std::array<MatA, kN> gamma;          // continuous closed loop Gamma_k
};

// e^{Gamma t} and G_i = integral_0^t e^{Gamma s} d_i d_i' e^{Gamma' s} ds for the three
// force axes (d_i = column kVel + i of the identity); see the file comment.
void closed_loop_step(const MatA& gamma, double t, MatA* expm, std::array<MatA, 3>* gram);

// Trace-optimal outer Minkowski sum of several ellipsoids (shape matrices):
// (sum sqrt(tr Q_i)) * sum Q_i / sqrt(tr Q_i); zero-trace terms are skipped.
template <int D, std::size_t M>
Eigen::Matrix<double, D, D> minkowski_sum(const std::array<Eigen::Matrix<double, D, D>, M>& q);
Mat3 minkowski_sum(const Mat3& a, const Mat3& b);

class FrsPropagator {
 public:
  FrsPropagator(const FrsOptions& options, const ModelParams& model);

  // Safe ellipsoids along the nominal trajectory (x, u) with the discrete linearisation
  // (a, b) of that trajectory (used for the LQR gains). No allocation.
  void compute(const std::array<State, kN + 1>& x, const std::array<Input, kN + 1>& u,
               const std::array<MatA, kN>& a, const std::array<MatB, kN>& b,
               SafeEllipsoids* out) const;
  // The same with a per-axis disturbance bound w_m,i (m/s^2, world axes, >= 0) instead of
  // options().disturbance_bound: the box |w_i| <= w_m,i (the estimator's residual bound).
  void compute(const std::array<State, kN + 1>& x, const std::array<Input, kN + 1>& u,
               const std::array<MatA, kN>& a, const std::array<MatB, kN>& b,
               const Eigen::Vector3d& disturbance_bound, SafeEllipsoids* out) const;

  const FrsOptions& options() const { return options_; }

 private:
  FrsOptions options_;
  ModelParams model_;
};

}  // namespace gust::nmpc

// Closed-form connection of two double-integrator states under a constant nominal force,
// used for the search heuristic and for the analytic "shot" to the goal.
//
// Model per axis: p'' = r + b, r the input acceleration (what the thrust produces beyond
// gravity compensation), b the nominal force (mass-normalised, world frame, m/s^2).
// Cost of a trajectory of duration T: J = integral ||r||^2 dt + rho T.
//
// For a fixed T, with p(0) = p0, p'(0) = v0, p(T) = p1, p'(T) = v1, the minimiser of
// integral ||p'' - b||^2 is the same cubic as the minimiser of integral ||p''||^2 (the
// Euler-Lagrange equation p'''' = 0 does not see b), and
//   integral ||p'' - b||^2 = integral ||p''||^2 - 2 b . (v1 - v0) + ||b||^2 T,
// so with D = p1 - p0 (per axis sums over x, y, z):
//   J(T) = 12 sum D^2 / T^3 - 12 sum D (v0 + v1) / T^2 + 4 sum (v0^2 + v0 v1 + v1^2) / T
//          + (rho + ||b||^2) T - 2 b . (v1 - v0).
// dJ/dT = 0 is the depressed quartic (rho + ||b||^2) T^4 - 4 C T^2 + 24 B T - 36 A = 0,
// solved in closed form (Ferrari); the smallest J over its positive roots is returned.
// J >= 0 always (an integral of a non-negative function plus rho T).
//
// Admissibility: with unbounded input and no obstacles this is the exact optimum of the
// search's own cost, so it never exceeds the true cost-to-go (limits and obstacles only
// raise it). The search multiplies it by heuristic_weight (weighted A*, bounded
// suboptimality, far fewer expansions).
#pragma once

#include <Eigen/Core>

namespace gust::frontend {

struct Connection {
  double duration = 0.0;  // s, the cost-optimal T (>= kMinConnectionTime)
  double cost = 0.0;      // J(duration)
};

constexpr double kMinConnectionTime = 1e-3;  // s: keeps the cubic finite for equal states

// J(T) for the given boundary states (T > 0).
double connection_cost(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                       const Eigen::Vector3d& p1, const Eigen::Vector3d& v1,
                       const Eigen::Vector3d& b, double rho, double duration);

// The T minimising J (and J there).
Connection optimal_connection(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                              const Eigen::Vector3d& p1, const Eigen::Vector3d& v1,
                              const Eigen::Vector3d& b, double rho);

// Coefficients of the connecting cubic over local time s in [0, T]: column k multiplies
// s^k, p(s) = c0 + c1 s + c2 s^2 + c3 s^3 (m, world frame).
Eigen::Matrix<double, 3, 4> connection_cubic(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                                             const Eigen::Vector3d& p1, const Eigen::Vector3d& v1,
                                             double duration);

// Real roots of x^4 + p x^2 + q x + r = 0 into roots[0..n), returns n (0..4).
int solve_depressed_quartic(double p, double q, double r, double roots[4]);
// Largest real root of x^3 + a x^2 + b x + c = 0.
double largest_cubic_root(double a, double b, double c);

}  // namespace gust::frontend

// Plausibility checks of incoming messages, one per type, shared by every consumer so
// that the frontend, the NMPC, the corridor and the tools agree on what a usable sample
// is. Each check returns "" when the sample is usable, else a short reason naming the
// field and the rule ("orientation: |q| = 1.300, must be 1 +- 0.01"). Checks look at
// plausibility, not only finiteness: unit quaternions, non-negative sigmas, magnitudes
// inside a physical envelope, strictly increasing path stamps, unit corridor normals.
// Stateless except ForceGate, which also refuses an estimate that jumps beyond its own
// uncertainty.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "gust/core/time.hpp"
#include "gust/msgs/fields.hpp"

namespace gust::msgs {

// Magnitudes no quadrotor state reaches; beyond them a sample is corrupt.
struct StateLimits {
  double max_abs_position = 1.0e4;  // m, per world axis
  double max_speed = 30.0;          // m/s, norm
  double max_body_rate = 35.0;      // rad/s, per body axis
  double quaternion_tolerance = 0.01;  // | |q| - 1 | allowed
};

// Odometry: finite fields, unit quaternion, speeds and rates within limits, sigmas >= 0.
// Status is not judged here (INITIALIZING / INVALID are valid messages, just not usable).
std::string check_odometry(const msg::Odometry& m, const StateLimits& limits = {});

// The physical envelope of an external force (mass-normalised, world): the vehicle can
// only counter |F|_inf <= thrust_max - g, so a larger estimate is a fault, not wind.
// envelope_from_thrust(thrust_max) gives that bound from the mass-normalised maximum
// collective thrust (m/s^2).
double envelope_from_thrust(double thrust_max);

// ExternalForce: finite force / sigma / nominal / residual, sigma and residual >= 0,
// |force|_inf and |nominal_force|_inf <= envelope (m/s^2).
std::string check_external_force(const msg::ExternalForce& m, double envelope);

// Goal: finite position, tolerance >= 0 and finite.
std::string check_goal(const msg::Goal& m);

// ReferencePath: >= 1 sample, dt > 0, finite p / v / a / yaw, strictly increasing t_ns,
// |p| within max_abs_position, |v| <= max_speed.
std::string check_reference_path(const msg::ReferencePath& m, const StateLimits& limits = {});

// Corridor: >= 1 polytope; each has 4..max_halfspaces halfspaces (fewer cannot bound a
// region of space) with finite unit normals (|a| = 1 +- 1e-3) and finite offsets of at
// most max_abs_position; every sample_polytope index in range.
std::string check_corridor(const msg::Corridor& m, int max_halfspaces, const StateLimits& limits = {});
// The corridor covers the path: one sample_polytope entry per sample, the same path_id,
// and every sample inside its polytope (a . p <= b + tolerance).
std::string check_corridor_holds_path(const msg::Corridor& c, const msg::ReferencePath& path,
                                      double tolerance = 0.02);

// Accepts external_force estimates that pass check_external_force and do not jump beyond
// their own uncertainty: on any axis, |F - F_prev| <= max(jump_floor, jump_sigmas *
// sqrt(sigma^2 + sigma_prev^2)). A jump that persists (confirm_count consecutive
// estimates, each consistent with the previous refused one) is a real step (a payload, a
// gust front) and is accepted; a single wild sample is not. Time is data: stamps only.
struct ForceGateOptions {
  double envelope = 9.81;    // m/s^2, |F|_inf bound (envelope_from_thrust)
  double jump_floor = 3.0;   // m/s^2, jumps below this are never refused (turbulence, gusts)
  double jump_sigmas = 6.0;  // jumps beyond this many combined sigmas are refused
  int confirm_count = 3;     // consecutive consistent estimates that confirm a step
  double reset_after_s = 1.0;  // s without an accepted estimate: the next one starts afresh
  std::string validate() const;  // "" or "field = value: must be rule"
};

class ForceGate {
 public:
  explicit ForceGate(const ForceGateOptions& options);
  // "" when accepted (the new reference for jumps), else why it was refused.
  std::string check(const msg::ExternalForce& m);
  uint64_t refused() const { return refused_; }

 private:
  ForceGateOptions options_;
  bool have_ = false;
  TimeNs stamp_ = 0;
  Eigen::Vector3d force_ = Eigen::Vector3d::Zero(), sigma_ = Eigen::Vector3d::Zero();
  int pending_ = 0;  // consecutive refused estimates consistent with each other
  Eigen::Vector3d pending_force_ = Eigen::Vector3d::Zero(), pending_sigma_ = Eigen::Vector3d::Zero();
  uint64_t refused_ = 0;
};

}  // namespace gust::msgs

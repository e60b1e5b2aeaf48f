// External forces acting on the vehicle, mass-normalised (m/s^2) in the world frame:
// force zones (boxes), a global wind and a payload's constant force. Gusts are a
// sinusoid plus Ornstein-Uhlenbeck turbulence stepped explicitly by advance(t) on a fixed
// grid, so the field is a deterministic function of (seed, t, p); nothing reads a clock.
// A payload's extra *mass* is not a force here: the Quadrotor carries it (see
// quadrotor.hpp) and the Simulator reports its equivalent force in ground truth.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "gust/core/time.hpp"

namespace gust::sim {

// g(t) = amplitude * sin(2 pi frequency t + phase) + OU(t); the OU process has stationary
// standard deviation turbulence_sigma (per axis) and correlation time turbulence_tau_s.
struct GustParams {
  Eigen::Vector3d amplitude = Eigen::Vector3d::Zero();         // m/s^2
  double frequency_hz = 0.0;                                   // Hz, >= 0
  double phase_rad = 0.0;                                      // rad
  Eigen::Vector3d turbulence_sigma = Eigen::Vector3d::Zero();  // m/s^2, >= 0
  double turbulence_tau_s = 1.0;                               // s, > 0
};

// Inside the box [min, max] (inclusive) the vehicle feels ramp(t) * (force + gust(t)),
// ramp(t) = clamp((t - active_from_s) / ramp_s, 0, 1): the zone switches on at
// active_from_s (sim time) and ramps in linearly; ramp_s = 0 is a step. Outside: 0.
struct ForceZone {
  std::string name;  // unique; benches find the zone to override by name
  Eigen::Vector3d min = Eigen::Vector3d::Zero();    // m, world
  Eigen::Vector3d max = Eigen::Vector3d::Zero();    // m, world
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // m/s^2
  double ramp_s = 0.0;                              // s, >= 0
  double active_from_s = 0.0;                       // s, >= 0
  GustParams gust;
};

struct PayloadParams {
  double mass_kg = 0.0;                             // kg, >= 0, added to the vehicle mass
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // m/s^2, constant, everywhere
};

struct ForceFieldSpec {
  std::vector<ForceZone> zones;
  Eigen::Vector3d wind_force = Eigen::Vector3d::Zero();  // m/s^2, everywhere, always
  GustParams wind_gust;
  PayloadParams payload;
};

class ForceField {
 public:
  // `step` is the OU grid (default 1 ms, the physics step). Throws std::invalid_argument
  // on a non-positive step or turbulence_tau_s.
  ForceField(const ForceFieldSpec& spec, uint64_t seed, TimeNs step = kNsPerMs);

  // Steps the turbulence on its grid up to t (grid points <= t). Earlier t is a no-op.
  void advance(TimeNs t);

  // Mass-normalised world-frame force at p and t (turbulence as of the last advance):
  // zones + global wind + payload.force. Never throws.
  Eigen::Vector3d force(const Eigen::Vector3d& p, TimeNs t) const;
  // The zones' part only, and whether p is in zone i.
  bool in_zone(size_t i, const Eigen::Vector3d& p) const;
  double ramp(size_t i, TimeNs t) const;

  const ForceFieldSpec& spec() const { return spec_; }

 private:
  struct Turbulence {
    GustParams params;
    std::mt19937_64 rng;
    Eigen::Vector3d state = Eigen::Vector3d::Zero();
  };
  Eigen::Vector3d gust(const Turbulence& g, TimeNs t) const;

  ForceFieldSpec spec_;
  TimeNs step_;
  TimeNs t_grid_ = 0;
  std::vector<Turbulence> zone_gusts_;
  Turbulence wind_gust_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

// Independent seeds for the simulator's random streams (forest, each sensor, gusts).
uint64_t derive_seed(uint64_t seed, uint64_t stream);

}  // namespace gust::sim

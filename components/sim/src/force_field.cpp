#include "gust/sim/force_field.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gust::sim {

uint64_t derive_seed(uint64_t seed, uint64_t stream) {
  // splitmix64 of a per-stream offset: well-separated streams from one user seed.
  uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

namespace {
constexpr uint64_t kWindStream = 1000;
constexpr uint64_t kZoneStreamBase = 1001;
}  // namespace

ForceField::ForceField(const ForceFieldSpec& spec, uint64_t seed, TimeNs step)
    : spec_(spec), step_(step) {
  if (step_ <= 0) throw std::invalid_argument("ForceField: step must be > 0");
  auto check = [](const GustParams& g) {
    if (!(g.turbulence_tau_s > 0)) throw std::invalid_argument("ForceField: turbulence_tau_s must be > 0");
  };
  check(spec_.wind_gust);
  wind_gust_.params = spec_.wind_gust;
  wind_gust_.rng.seed(derive_seed(seed, kWindStream));
  for (size_t i = 0; i < spec_.zones.size(); ++i) {
    check(spec_.zones[i].gust);
    Turbulence g;
    g.params = spec_.zones[i].gust;
    g.rng.seed(derive_seed(seed, kZoneStreamBase + i));
    zone_gusts_.push_back(g);
  }
  // Start the turbulence in its stationary distribution, not at zero.
  auto init = [this](Turbulence* g) {
    for (int a = 0; a < 3; ++a) g->state[a] = g->params.turbulence_sigma[a] * normal_(g->rng);
  };
  init(&wind_gust_);
  for (auto& g : zone_gusts_) init(&g);
}

void ForceField::advance(TimeNs t) {
  const double dt = to_sec(step_);
  auto step_one = [&](Turbulence* g) {
    // Exact discretisation of dx = -x/tau dt + sigma sqrt(2/tau) dW.
    const double phi = std::exp(-dt / g->params.turbulence_tau_s);
    const double k = std::sqrt(1.0 - phi * phi);
    for (int a = 0; a < 3; ++a) {
      const double s = g->params.turbulence_sigma[a];
      const double n = normal_(g->rng);  // always drawn: streams independent of sigma
      g->state[a] = phi * g->state[a] + s * k * n;
    }
  };
  while (t_grid_ + step_ <= t) {
    t_grid_ += step_;
    step_one(&wind_gust_);
    for (auto& g : zone_gusts_) step_one(&g);
  }
}

Eigen::Vector3d ForceField::gust(const Turbulence& g, TimeNs t) const {
  Eigen::Vector3d out = g.state;
  if (g.params.frequency_hz > 0)
    out += g.params.amplitude *
           std::sin(2.0 * M_PI * g.params.frequency_hz * to_sec(t) + g.params.phase_rad);
  return out;
}

bool ForceField::in_zone(size_t i, const Eigen::Vector3d& p) const {
  const ForceZone& z = spec_.zones[i];
  return (p.array() >= z.min.array()).all() && (p.array() <= z.max.array()).all();
}

double ForceField::ramp(size_t i, TimeNs t) const {
  const ForceZone& z = spec_.zones[i];
  const double since = to_sec(t) - z.active_from_s;
  if (since < 0) return 0.0;
  if (z.ramp_s <= 0) return 1.0;
  return std::min(1.0, since / z.ramp_s);
}

Eigen::Vector3d ForceField::force(const Eigen::Vector3d& p, TimeNs t) const {
  Eigen::Vector3d f = spec_.wind_force + gust(wind_gust_, t) + spec_.payload.force;
  for (size_t i = 0; i < spec_.zones.size(); ++i) {
    if (!in_zone(i, p)) continue;
    const double k = ramp(i, t);
    if (k > 0) f += k * (spec_.zones[i].force + gust(zone_gusts_[i], t));
  }
  return f;
}

}  // namespace gust::sim

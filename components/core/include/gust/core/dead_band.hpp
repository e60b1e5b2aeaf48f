// Per-axis dead band with hysteresis for the nominal external force.
//
// An axis whose estimate is 0 (inactive) passes once |F_i| >= enter; it stays active, and
// passes the raw value, until |F_i| < enter - hysteresis. Without the hysteresis an
// estimate hovering at the band edge (a 0.5 m/s^2 wind read as 0.5 +- 0.05) toggles the
// accepted force between 0 and 0.5 on every estimate, and each toggle is a replan.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>

namespace gust {

class ForceDeadBand {
 public:
  // enter >= 0, 0 <= hysteresis <= enter (the callers' configs validate both).
  ForceDeadBand(double enter, double hysteresis) : enter_(enter), release_(enter - hysteresis) {}

  Eigen::Vector3d apply(const Eigen::Vector3d& raw) {
    Eigen::Vector3d out = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) {
      const double m = std::abs(raw[i]);
      active_[i] = active_[i] ? m >= release_ : m >= enter_;
      // enter = 0: no dead band at all.
      if (active_[i] || enter_ == 0.0) out[i] = raw[i];
    }
    return out;
  }
  void reset() { active_ = {false, false, false}; }

 private:
  double enter_;
  double release_;
  std::array<bool, 3> active_{false, false, false};
};

}  // namespace gust

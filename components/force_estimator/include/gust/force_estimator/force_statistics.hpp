// ForceStatistics: splits the stream of per-keyframe force estimates into the paper's
// nominal force b_ext (what planning uses) and a bound on the residual w = F - b_ext
// (what the NMPC's reachable set covers), from on-line statistics. Plain algorithm: no
// bus, no clock, time is the estimates' stamps.
//
//   nominal_i   = median of the valid estimates of the last nominal_horizon_s (axis i);
//                 robust to outliers and flat in turbulence, unlike the raw estimate,
//                 which jumps at every keyframe.
//   residual_i  = residual_quantile of |F_i - nominal_i| over the last residual_window_s
//                 + sigma_gain * sigma_i (the estimate's own 1-sigma: the true force is
//                 F +- sigma, so the bound covers the estimator's error too).
//   Step: when step_samples consecutive estimates are all on the same side of the
//   nominal by more than max(step_threshold, step_bound_factor * residual_i) on an axis
//   (a payload hooked on, a gust front), the nominal history of that axis restarts from
//   those estimates: the nominal settles within step_samples keyframes of the estimate
//   crossing the threshold (0.2 s at 20 Hz; tests/force_estimator/force_statistics_test.cpp
//   measures it), not after the whole horizon. Those samples' residuals are dropped from
//   the residual window (they measured the step, not the turbulence).
//   A gap of more than max_gap_s without a valid estimate restarts everything; the
//   output is valid once min_samples estimates are in (nominal_valid).
// Cost per update: O(window) (nth_element over <= residual_window_s x rate samples).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <string>

#include "gust/core/time.hpp"

namespace gust {
class ConfigNode;
}

namespace gust::force_estimator {

// Section `statistics` of config/force_estimator.yaml; every key optional.
struct ForceStatisticsOptions {
  double nominal_horizon_s = 2.0;   // `nominal_horizon_s`, in [0.1, 60]
  double residual_window_s = 4.0;   // `residual_window_s`, in [0.5, 120]
  double residual_quantile = 0.95;  // `residual_quantile`, in (0, 1]
  double sigma_gain = 2.0;          // `sigma_gain`, in [0, 10]
  int min_samples = 5;              // `min_samples`, in [1, 1000]
  double step_threshold = 0.8;      // m/s^2, `step_threshold`, > 0
  double step_bound_factor = 1.5;   // `step_bound_factor`, >= 0
  int step_samples = 4;             // `step_samples`, in [1, 100]
  double max_gap_s = 1.0;           // s, `max_gap_s`, > 0

  // "" when valid, else "field = value: must be rule".
  std::string validate() const;
  static ForceStatisticsOptions load(const ConfigNode& node);
};

struct ForceStatisticsOutput {
  Eigen::Vector3d nominal = Eigen::Vector3d::Zero();         // m/s^2, world
  Eigen::Vector3d residual_bound = Eigen::Vector3d::Zero();  // m/s^2, world, >= 0
  bool valid = false;                                        // >= min_samples since the last restart
  bool step = false;                                         // a step was detected on this update
  uint32_t step_count = 0;                                   // steps since construction
  TimeNs last_step = 0;                                      // stamp of the last step, 0: none
};

class ForceStatistics {
 public:
  // Throws std::invalid_argument when options.validate() fails.
  explicit ForceStatistics(const ForceStatisticsOptions& options);

  // One estimate at `stamp` (increasing). Invalid estimates (valid = false) do not enter
  // the statistics; they only age them. Returns the statistics after this estimate.
  const ForceStatisticsOutput& update(TimeNs stamp, const Eigen::Vector3d& force, const Eigen::Vector3d& sigma,
                                      bool valid);
  const ForceStatisticsOutput& output() const { return out_; }
  void reset();

 private:
  struct Sample {
    TimeNs t;
    Eigen::Vector3d f;
  };
  struct Residual {
    TimeNs t;
    Eigen::Vector3d r;  // |F - nominal| at the time of the sample
  };
  double axis_median(int axis) const;
  double axis_quantile(int axis) const;

  ForceStatisticsOptions options_;
  std::deque<Sample> samples_[3];  // per axis: steps restart one axis only
  std::deque<Residual> residuals_;
  int run_[3] = {0, 0, 0};  // consecutive estimates beyond the step threshold, signed
  int count_ = 0;           // valid estimates since the last restart
  TimeNs last_valid_ = 0;
  bool have_valid_ = false;
  Eigen::Vector3d sigma_ = Eigen::Vector3d::Zero();
  mutable std::vector<double> scratch_;
  ForceStatisticsOutput out_;
};

}  // namespace gust::force_estimator

#include "gust/force_estimator/force_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "gust/core/config.hpp"
#include "gust/core/validate.hpp"

namespace gust::force_estimator {

namespace {
using validate::in;
using validate::in_open_lo;
using validate::num;
using validate::pos;

std::string bad(const char* key, double v, const char* rule) { return std::string(key) + " = " + num(v) + ": must be " + rule; }
}  // namespace

std::string ForceStatisticsOptions::validate() const {
  if (!in(nominal_horizon_s, 0.1, 60)) return bad("nominal_horizon_s", nominal_horizon_s, "in [0.1, 60]");
  if (!in(residual_window_s, 0.5, 120)) return bad("residual_window_s", residual_window_s, "in [0.5, 120]");
  if (!in_open_lo(residual_quantile, 0, 1)) return bad("residual_quantile", residual_quantile, "in (0, 1]");
  if (!in(sigma_gain, 0, 10)) return bad("sigma_gain", sigma_gain, "in [0, 10]");
  if (min_samples < 1 || min_samples > 1000) return bad("min_samples", min_samples, "in [1, 1000]");
  if (!pos(step_threshold)) return bad("step_threshold", step_threshold, "> 0");
  if (!in(step_bound_factor, 0, 100)) return bad("step_bound_factor", step_bound_factor, "in [0, 100]");
  if (step_samples < 1 || step_samples > 100) return bad("step_samples", step_samples, "in [1, 100]");
  if (!pos(max_gap_s)) return bad("max_gap_s", max_gap_s, "> 0");
  return "";
}

ForceStatisticsOptions ForceStatisticsOptions::load(const ConfigNode& n) {
  ForceStatisticsOptions o;
  o.nominal_horizon_s = n.get<double>("nominal_horizon_s", o.nominal_horizon_s, in_range(0.1, 60.0));
  o.residual_window_s = n.get<double>("residual_window_s", o.residual_window_s, in_range(0.5, 120.0));
  o.residual_quantile = n.get<double>("residual_quantile", o.residual_quantile, in_range(1e-6, 1.0));
  o.sigma_gain = n.get<double>("sigma_gain", o.sigma_gain, in_range(0.0, 10.0));
  o.min_samples = n.get<int>("min_samples", o.min_samples, in_range(1, 1000));
  o.step_threshold = n.get<double>("step_threshold", o.step_threshold, in_range(1e-6, 100.0));
  o.step_bound_factor = n.get<double>("step_bound_factor", o.step_bound_factor, in_range(0.0, 100.0));
  o.step_samples = n.get<int>("step_samples", o.step_samples, in_range(1, 100));
  o.max_gap_s = n.get<double>("max_gap_s", o.max_gap_s, in_range(1e-3, 60.0));
  return o;
}

ForceStatistics::ForceStatistics(const ForceStatisticsOptions& options) : options_(options) {
  if (const std::string b = options_.validate(); !b.empty()) throw std::invalid_argument("ForceStatisticsOptions: " + b);
}

void ForceStatistics::reset() {
  for (auto& s : samples_) s.clear();
  residuals_.clear();
  for (int& r : run_) r = 0;
  count_ = 0;
  have_valid_ = false;
  out_.valid = false;
  out_.step = false;
  out_.nominal.setZero();
  out_.residual_bound.setZero();
}

double ForceStatistics::axis_median(int axis) const {
  scratch_.clear();
  for (const Sample& s : samples_[axis]) scratch_.push_back(s.f[axis]);
  if (scratch_.empty()) return 0.0;
  const size_t mid = scratch_.size() / 2;
  std::nth_element(scratch_.begin(), scratch_.begin() + mid, scratch_.end());
  const double hi = scratch_[mid];
  if (scratch_.size() % 2 == 1) return hi;
  return 0.5 * (hi + *std::max_element(scratch_.begin(), scratch_.begin() + mid));
}

double ForceStatistics::axis_quantile(int axis) const {
  scratch_.clear();
  for (const Residual& r : residuals_) scratch_.push_back(r.r[axis]);
  if (scratch_.empty()) return 0.0;
  const size_t k = static_cast<size_t>(
      std::clamp(std::ceil(options_.residual_quantile * static_cast<double>(scratch_.size())) - 1.0, 0.0,
                 static_cast<double>(scratch_.size() - 1)));
  std::nth_element(scratch_.begin(), scratch_.begin() + static_cast<long>(k), scratch_.end());
  return scratch_[k];
}

const ForceStatisticsOutput& ForceStatistics::update(TimeNs stamp, const Eigen::Vector3d& force,
                                                     const Eigen::Vector3d& sigma, bool valid) {
  out_.step = false;
  if (have_valid_ && stamp - last_valid_ > from_sec(options_.max_gap_s)) reset();
  if (!valid || !force.allFinite() || !sigma.allFinite()) return out_;
  have_valid_ = true;
  last_valid_ = stamp;
  sigma_ = sigma.cwiseAbs();

  const bool settled = count_ >= options_.min_samples;
  const Eigen::Vector3d nominal_before = out_.nominal;
  bool step = false;
  if (settled) {
    for (int i = 0; i < 3; ++i) {
      const double dev = force[i] - nominal_before[i];
      const double threshold = std::max(options_.step_threshold, options_.step_bound_factor * out_.residual_bound[i]);
      if (std::abs(dev) <= threshold) {
        run_[i] = 0;
        continue;
      }
      const int sign = dev > 0 ? 1 : -1;
      run_[i] = run_[i] * sign > 0 ? run_[i] + sign : sign;
      if (std::abs(run_[i]) < options_.step_samples) continue;
      // A new level: restart this axis from the run's estimates (the newest step_samples - 1
      // kept, this one added below); the run's residuals measured the step, drop them.
      const size_t keep = static_cast<size_t>(options_.step_samples - 1);
      while (samples_[i].size() > keep) samples_[i].pop_front();
      const TimeNs run_start = samples_[i].empty() ? stamp : samples_[i].front().t;
      while (!residuals_.empty() && residuals_.back().t >= run_start) residuals_.pop_back();
      run_[i] = 0;
      step = true;
    }
  }
  const TimeNs horizon = from_sec(options_.nominal_horizon_s);
  for (int i = 0; i < 3; ++i) {
    samples_[i].push_back({stamp, force});
    while (samples_[i].size() > 1 && stamp - samples_[i].front().t > horizon) samples_[i].pop_front();
    out_.nominal[i] = axis_median(i);
  }
  // The residual against the nominal the consumers held when this estimate came: what the
  // reachable set had to cover.
  if (!step) residuals_.push_back({stamp, (force - (settled ? nominal_before : out_.nominal)).cwiseAbs()});
  const TimeNs window = from_sec(options_.residual_window_s);
  while (!residuals_.empty() && stamp - residuals_.front().t > window) residuals_.pop_front();
  for (int i = 0; i < 3; ++i) out_.residual_bound[i] = axis_quantile(i) + options_.sigma_gain * sigma_[i];

  ++count_;
  out_.valid = count_ >= options_.min_samples;
  if (step) {
    out_.step = true;
    ++out_.step_count;
    out_.last_step = stamp;
  }
  return out_;
}

}  // namespace gust::force_estimator

// ForceEstimatorComponent: the gust_force_estimator process around SlidingWindowEstimator.
//
// Inputs (all sensor class: best effort, keep last; stamps are capture times on the bus clock)
//   imu (msg::Imu, 400 Hz): body specific force and angular rate. Each sample is handed to
//     the estimator, which then builds every keyframe the buffered data allows (and solves
//     after each); then the odometry is published. The IMU is the clock of the estimator:
//     a keyframe at a pose time waits until IMU samples cover that time.
//   rotor_speeds (msg::RotorSpeeds, 100 Hz): exactly 4 entries (rad/s, >= 0, the
//     simulator's / mixer's rotor order); buffered for the dynamics factor.
//   Without rotor speeds (`thrust_source: commanded_setpoint`, a vehicle without ESC
//     telemetry, docs/hardware.md): rotor_speeds is not read; the dynamics factor takes the
//     collective thrust the NMPC commands instead, trajectory_setpoint.thrust (m/s^2, when
//     attitude_valid) stamped header stamp + `commanded_thrust_lead_s` (default 0: the
//     setpoint's stamp; 0.2, the NMPC's setpoint_lead_s, measured worse). What the
//     vehicle's controller does beyond that command (its tracking corrections, motor lag)
//     then reads as external force: less accurate, measured in docs/hardware.md (wind
//     corridor: body-z force RMS error 0.13 m/s^2 against 0.014 with rotor speeds).
//   pose_measurement (msg::PoseMeasurement, 20 Hz): world-frame pose with its sigmas
//     (<= 0 or non-finite: the configured ones). Buffered; a pose that arrives after the
//     IMU already covers its stamp (sensor latency) becomes a keyframe at once.
//   Samples with non-finite values or the wrong size (rotor_speeds not 4 entries), and
//   out-of-order or duplicate stamps, are dropped and counted (input_rejects(),
//   estimator().drops()); a warning names the stream and reason at most once a second.
//   Nothing throws in a handler.
// Outputs
//   external_force (msg::ExternalForce, command class: reliable, keep last), one per
//     keyframe (the pose rate, 20 Hz; keyframe_period_s while poses are lost): the
//     mass-normalised external force in the WORLD frame (m/s^2, mean over the interval
//     before the keyframe stamp), its 1-sigma per world axis, the body-frame
//     accelerometer bias, status (INITIALIZING / OK / DEGRADED / INVALID), valid (status
//     OK or DEGRADED, every sigma <= validity.max_force_sigma, enough keyframes since
//     (re)initialisation), window size and the keyframe's update time. Stamp = keyframe time.
//     Plus the force statistics (ForceStatistics, force_statistics.hpp): nominal_force (per-axis
//     median of the valid estimates over statistics.nominal_horizon_s, restarted on a
//     detected step), residual_bound (quantile of |force - nominal| + sigma_gain * sigma),
//     nominal_valid, step_count and last_step_ns. Planning uses the nominal force, the
//     NMPC's reachable set the residual bound.
//   odometry (msg::Odometry, sensor class), at IMU rate (every `odometry_decimation`-th
//     accepted IMU sample) once the window is initialised: p, v, q, bias-corrected body
//     rate propagated from the newest window keyframe, with sigmas growing since that
//     keyframe. Stamp = the IMU sample's time.
// Parameters: ForceEstimatorComponentConfig (config/force_estimator.yaml).
// Time budget: an IMU sample without a new keyframe costs one midpoint step (~µs). A
//   keyframe costs preintegration + one Ceres solve (capped at solver.max_solve_time_s,
//   20 ms by default) + marginalisation + covariance: measured 1.6 ms median, 11 ms max on
//   the payload hover run of tests/force_estimator/component_test.cpp (shared 2-core
//   machine; bench/force_estimator reports solve_ms_median / solve_ms_max), inside the
//   50 ms keyframe period. Samples arriving during a solve queue on the bus executor.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gust/core/bus.hpp"
#include "gust/core/config.hpp"
#include "gust/core/log.hpp"
#include "gust/force_estimator/estimator_config.hpp"
#include "gust/force_estimator/force_statistics.hpp"
#include "gust/force_estimator/sliding_window_estimator.hpp"
#include "gust/msgs/messages.hpp"

namespace gust::force_estimator {

struct ForceEstimatorComponentConfig {
  EstimatorConfig estimator;    // section `estimator` (EstimatorConfig::load)
  ForceStatisticsOptions statistics;  // section `statistics` (nominal force, residual bound)
  int odometry_decimation = 1;  // `odometry_decimation`, in [1, 100]: publish every N-th IMU sample
  enum class ThrustSource { kRotorSpeeds, kCommandedSetpoint };
  ThrustSource thrust_source = ThrustSource::kRotorSpeeds;  // `thrust_source`: rotor_speeds | commanded_setpoint
  double commanded_thrust_lead_s = 0.0;  // `commanded_thrust_lead_s`, in [0, 1]

  // Reads the whole file (top-level keys above); throws ConfigError naming the key.
  static ForceEstimatorComponentConfig load(const ConfigNode& root);
};

// Samples the component itself rejected before the estimator saw them (the estimator
// counts non-finite, out-of-order and duplicate samples in its DropCounters).
struct InputRejects {
  uint64_t rotor_speeds_wrong_size = 0;  // not exactly 4 entries
  uint64_t total() const { return rotor_speeds_wrong_size; }
};

const char* to_string(msg::EstimateStatus s);
msg::EstimateStatus to_msg(EstimateStatus s);

class ForceEstimatorComponent {
 public:
  // Throws std::invalid_argument naming the field if config.estimator is invalid.
  ForceEstimatorComponent(Bus& bus, const ForceEstimatorComponentConfig& config);

  const SlidingWindowEstimator& estimator() const { return estimator_; }
  const InputRejects& input_rejects() const { return rejects_; }
  // Every dropped input sample: the component's rejects plus the estimator's drops.
  uint64_t dropped_total() const {
    return rejects_.total() + static_cast<uint64_t>(estimator_.drops().total());
  }
  uint64_t published_forces() const { return published_forces_; }
  uint64_t published_odometry() const { return published_odometry_; }
  uint64_t valid_forces() const { return valid_forces_; }
  const ForceStatisticsOutput& statistics() const { return statistics_.output(); }
  // Keyframe updates that hit the solve-time cap.
  uint64_t time_capped_solves() const { return time_capped_; }

 private:
  void on_imu(const msg::Imu& m);
  void on_rotor_speeds(const msg::RotorSpeeds& m);
  void on_setpoint(const msg::TrajectorySetpoint& m);
  void on_pose(const msg::PoseMeasurement& m);
  void process();
  void publish_force(const ForceEstimate& e, const SolveSummary& s);
  void publish_odometry();
  // Warns (rate-limited) when the estimator's drop counters moved since `before`.
  void report_drop(const char* stream, const DropCounters& before, TimeNs stamp);
  void warn_drop(const char* stream, const std::string& reason, TimeNs stamp);

  Bus& bus_;
  ForceEstimatorComponentConfig config_;
  SlidingWindowEstimator estimator_;
  ForceStatistics statistics_;
  Publisher<msg::ExternalForce> force_pub_;
  Publisher<msg::Odometry> odom_pub_;
  std::vector<ForceEstimate> estimates_;  // reused by process()
  std::vector<SolveSummary> summaries_;
  InputRejects rejects_;
  TimeNs last_odom_stamp_ = 0;
  bool odom_published_ = false;
  int odom_skip_ = 0;  // IMU samples since the last published odometry
  EstimateStatus last_status_ = EstimateStatus::kInitializing;
  uint64_t published_forces_ = 0, published_odometry_ = 0, valid_forces_ = 0, time_capped_ = 0;
  uint32_t seq_force_ = 0, seq_odom_ = 0;
  RateLimiter drop_limiter_{kNsPerSec};
  RateLimiter solve_limiter_{kNsPerSec};
};

}  // namespace gust::force_estimator

// Sliding-window visual(pose)-inertial-dynamics estimator of the external force
// (VID-Fusion style), solved with Ceres. See REFERENCE.md §Force estimator.
//
// Keyframes at the pose-measurement times; each holds p, q, v, b_a, b_g and F, the
// mass-normalised world-frame external force averaged over the interval before it.
// Factors: marginalisation prior on the oldest keyframe, IMU and dynamics (thrust)
// preintegration and a force random walk between consecutive keyframes, a pose factor
// per keyframe that has a pose. After each solve the oldest keyframe is marginalised
// (Schur complement, F included) once the window is full.
//
// Use (time is data: nothing here reads a clock except the wall-time figures of the
// summary and Ceres' solve-time cap):
//   SlidingWindowEstimator est(config);
//   est.add_imu(m); est.add_rotor_speeds(r); est.add_pose(p);  // any order, any rate
//   est.process(&estimates, &summaries);   // keyframes the buffered data allows
//   est.odometry(&odom);                   // newest state at IMU rate
//
// Lost poses: once the IMU runs window.pose_timeout_s past the newest keyframe, pose-less
// keyframes follow every window.keyframe_period_s (status kDegraded, covariance growing);
// the first pose newer than the newest keyframe brings the window back to kOk. Invalid,
// out-of-order and duplicate samples are dropped and counted (drops()); nothing throws
// after construction.
#pragma once

#include <ceres/manifold.h>

#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gust/force_estimator/estimator_config.hpp"
#include "gust/force_estimator/factors.hpp"
#include "gust/force_estimator/preintegration.hpp"
#include "gust/force_estimator/types.hpp"

namespace gust::force_estimator {

// One keyframe update (preintegration, solve, marginalisation, covariance).
struct SolveSummary {
  TimeNs stamp = 0;                // keyframe time
  bool usable = false;             // the solution was accepted (else the window kept its guess)
  std::string termination;         // Ceres termination type (CONVERGENCE, NO_CONVERGENCE, ...)
  std::string message;             // Ceres message, or why the update was special
  int iterations_requested = 0;
  int iterations_used = 0;
  bool hit_time_cap = false;       // stopped by solver.max_solve_time_s
  double initial_cost = 0.0, final_cost = 0.0;
  int keyframes = 0;               // in the window during the solve
  bool has_pose = false;
  bool has_dynamics = false;       // the new interval got a dynamics factor
  bool marginalized = false;
  int repropagated = 0;            // intervals re-integrated at a moved bias
  bool reset = false;              // the window was reset (divergence or IMU gap)
  EstimateStatus status = EstimateStatus::kInitializing;
  double preintegration_ms = 0.0, solve_ms = 0.0, marginalization_ms = 0.0,
         covariance_ms = 0.0, total_ms = 0.0;
  std::string to_string() const;  // one line
};

class SlidingWindowEstimator {
 public:
  // Throws std::invalid_argument naming the field if config.validate() fails.
  explicit SlidingWindowEstimator(const EstimatorConfig& config);
  ~SlidingWindowEstimator();
  SlidingWindowEstimator(const SlidingWindowEstimator&) = delete;
  SlidingWindowEstimator& operator=(const SlidingWindowEstimator&) = delete;

  void add_imu(const ImuMeasurement& m);
  void add_rotor_speeds(const RotorSpeedMeasurement& m);
  // Without rotor speeds (no ESC telemetry): a commanded mass-normalised collective thrust
  // (m/s^2, along body z) at `stamp`, e.g. the NMPC's setpoint thrust. Feeds the same
  // dynamics factor as add_rotor_speeds (use one or the other); non-finite or negative
  // values and out-of-order stamps are dropped and counted as rotor samples.
  void add_commanded_thrust(TimeNs stamp, double thrust_mps2);
  void add_pose(const PoseMeasurement& m);

  // Creates every keyframe the buffered data allows and solves after each one; appends
  // one estimate (and summary, if asked) per keyframe. Returns how many were appended.
  int process(std::vector<ForceEstimate>* estimates, std::vector<SolveSummary>* summaries = nullptr);

  // State at the newest IMU sample, propagated from the newest keyframe. False until
  // the first keyframe exists.
  bool odometry(OdometryEstimate* out) const;

  const DropCounters& drops() const { return drops_; }
  const EstimatorConfig& config() const { return config_; }
  bool initialized() const { return !window_.empty(); }
  int window_size() const { return static_cast<int>(window_.size()); }
  int64_t resets() const { return resets_; }
  // Forgets the window (raw buffers kept); the next usable pose re-initialises.
  void reset();

 private:
  struct Keyframe {
    TimeNs stamp = 0;
    KeyframeState state;
    std::unique_ptr<PoseFactor> pose;  // null: pose-less keyframe
    // The interval from the previous keyframe (all null on the oldest keyframe).
    std::unique_ptr<Preintegration> pre;
    std::unique_ptr<ImuFactor> imu;
    std::unique_ptr<DynamicsFactor> dyn;  // null when rotor speeds did not cover it
    std::unique_ptr<ForceWalkFactor> walk;
  };
  bool ready_pose(PoseMeasurement* pose);
  bool pose_less_due(TimeNs* t);
  void add_keyframe(TimeNs t, const std::optional<PoseMeasurement>& pose, ForceEstimate* est,
                    SolveSummary* summary);
  bool build_interval(TimeNs t0, TimeNs t1, std::vector<ImuMeasurement>* imu,
                      std::vector<ThrustSample>* thrust) const;
  void solve(SolveSummary* summary);
  void repropagate(SolveSummary* summary);
  void marginalize_oldest();
  bool newest_covariance(Eigen::Matrix<double, 18, 18>* cov) const;
  void rebase_odometry();
  void prune_buffers();
  std::vector<const Factor*> factors_between(size_t k) const;

  EstimatorConfig config_;
  PreintegrationNoise noise_;
  std::unique_ptr<ceres::Manifold> manifold_;

  std::deque<Keyframe> window_;
  std::unique_ptr<PriorFactor> prior_;  // on window_.front()
  int keyframes_since_init_ = 0;
  int64_t resets_ = 0;

  std::deque<ImuMeasurement> imu_;
  std::deque<ThrustSample> thrust_;
  void push_thrust(TimeNs stamp, double thrust_mps2);
  std::deque<PoseMeasurement> poses_;  // accepted, not yet turned into keyframes
  std::optional<TimeNs> last_imu_, last_rotor_, last_pose_;
  DropCounters drops_;

  // Odometry: state at odom_.stamp propagated from the newest keyframe.
  OdometryEstimate odom_;
  ImuMeasurement odom_imu_;  // IMU value at odom_.stamp
  Eigen::Vector3d odom_ba_ = Eigen::Vector3d::Zero(), odom_bg_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d kf_pos_var_ = Eigen::Vector3d::Zero(), kf_vel_var_ = Eigen::Vector3d::Zero();
  TimeNs odom_base_stamp_ = 0;
  EstimateStatus status_ = EstimateStatus::kInitializing;
};

}  // namespace gust::force_estimator

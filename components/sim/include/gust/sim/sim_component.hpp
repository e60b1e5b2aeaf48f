// SimComponent: the gust_sim process around Simulator.
//
// Inputs
//   trajectory_setpoint (msg::TrajectorySetpoint, command class, exclusive ownership: the
//     bus delivers the strongest live writer only, the NMPC at strength 100): every sample
//     goes through the SetpointGuard (gust/sim/setpoint_guard.hpp, config section
//     `setpoint_guard`) with the vehicle's true position and velocity. Accepted ones are
//     handed to the autopilot at receive time; the others (source_id other than
//     `accepted_source` (default "nmpc"), non-finite, stale or future stamp, outside the
//     geofence (default: the scenario's world bounds shrunk by 0.3 m), too far from the
//     vehicle or the previous setpoint, beyond the speed / acceleration / yaw-rate / tilt /
//     thrust limits) are dropped, counted by reason and warned about at most once a second.
//   Setpoint loss (no accepted setpoint for `setpoint_timeout_s`, 0.5 s): the vehicle
//     brakes and holds; after `land_timeout_s` (5 s) in hold it lands; an accepted
//     setpoint before touchdown resumes tracking. Before the first accepted setpoint it
//     holds the start pose. Each transition is a sim_events event (SIM_TRACKING,
//     SIM_FAILSAFE_HOLD, SIM_FAILSAFE_LAND; touchdown: SIM_INFO then SIM_FINISHED
//     "landed") and a log line.
// Outputs (stamps are capture times, on the bus clock)
//   imu 400 Hz, rotor_speeds 100 Hz, pose_measurement 20 Hz (released after its latency),
//   depth_points 15 Hz (sensor frame + sensor pose), ground_truth 100 Hz (evaluation
//   only), sim_events on event (latched); rates from the scenario's sensors section.
// Timer: `step_rate_hz` (default 400 Hz): applies the guard's due timeouts (hold / land
//   at their exact time), advances the physics to bus.now() and publishes what was sampled. Simulated time 0 is bus.now() at construction, so over DDS stamps
//   are wall clock and in lockstep they are simulated time.
// When the run ends (goal(s) reached, collision, landing, time limit) it publishes
// SIM_FINISHED with the summary JSON and calls on_finished (the app stops its bus).
// end_run() ends it from outside (gust_sim on SIGINT/SIGTERM: end_reason "interrupted"),
// also with SIM_FINISHED. Before tearing the bus down the app calls
// wait_for_events_acknowledged(): SIM_FINISHED then has reached every matched reader.
#pragma once

#include <functional>

#include "gust/core/bus.hpp"
#include "gust/core/config.hpp"
#include "gust/core/log.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/sim/setpoint_guard.hpp"
#include "gust/sim/simulator.hpp"

namespace gust::sim {

struct SimComponentConfig {
  double step_rate_hz = 400.0;  // `step_rate_hz`, in [50, 2000]: publish granularity
  SetpointGuardConfig setpoint_guard;  // `setpoint_guard: {...}`

  static SimComponentConfig load(const ConfigNode& root);
};

class SimComponent {
 public:
  // Throws std::invalid_argument when the guard's geofence margin leaves no room in the
  // scenario's world.
  SimComponent(Bus& bus, const Scenario& scenario, const SimComponentConfig& config,
               std::function<void(const Summary&)> on_finished = {});

  const Simulator& simulator() const { return sim_; }
  bool finished() const { return sim_.finished(); }
  // Ends the run now if it is still going: publishes what was sampled and SIM_FINISHED
  // (end_reason = reason). Does not call on_finished. From the app, between spins.
  void end_run(const std::string& reason);
  // Blocks until every matched reader of sim_events has acknowledged every event (so
  // SIM_FINISHED), at most `timeout`; true if they all have. From the app after the bus
  // stopped spinning, never from a handler.
  bool wait_for_events_acknowledged(TimeNs timeout) { return event_pub_.wait_for_acknowledgments(timeout); }
  int event_readers() const { return event_pub_.matched(); }
  uint64_t rejected_setpoints() const { return guard_.rejected_total(); }
  const SetpointGuard& guard() const { return guard_; }
  // Simulated time 0 on the bus clock.
  TimeNs epoch() const { return epoch_; }

 private:
  void on_setpoint(const msg::TrajectorySetpoint& sp);
  void on_step();
  void apply(const std::vector<FailsafeTransition>& transitions);
  void publish(const SimOutputs& out);

  Bus& bus_;
  Simulator sim_;
  TimeNs epoch_;
  std::function<void(const Summary&)> on_finished_;
  bool finished_reported_ = false;
  SetpointGuard guard_;
  RateLimiter warn_limiter_{kNsPerSec};
  uint32_t seq_imu_ = 0, seq_rotor_ = 0, seq_pose_ = 0, seq_depth_ = 0, seq_truth_ = 0, seq_event_ = 0;
  Publisher<msg::Imu> imu_pub_;
  Publisher<msg::RotorSpeeds> rotor_pub_;
  Publisher<msg::PoseMeasurement> pose_pub_;
  Publisher<msg::PointCloud> depth_pub_;
  Publisher<msg::GroundTruth> truth_pub_;
  Publisher<msg::SimEvent> event_pub_;
};

}  // namespace gust::sim

// A PX4-like peer for tests: it speaks exactly PX4's uXRCE-DDS topics and types (as the
// Micro XRCE-DDS Agent exposes a PX4 v1.16 flight controller) and flies gust_sim's
// vehicle (gust::sim::Simulator) with them:
//   out  /rt/fmu/out/vehicle_odometry   from the simulated pose sensor (NED / FRD, its
//                                       noise and latency: timestamp_sample = capture)
//        /rt/fmu/out/sensor_combined    from the simulated IMU (FRD)
//        /rt/fmu/out/esc_status         from the simulated rotor speeds (RPM), if esc_status
//        /rt/fmu/out/vehicle_status_v1  5 Hz and on change
//        /rt/fmu/out/vehicle_command_ack
//   in   /rt/fmu/in/offboard_control_mode, trajectory_setpoint, vehicle_command
// Stamps are microseconds since the peer's "boot", boot_age_s before it started.
// Offboard logic as PX4's commander: DO_SET_MODE offboard is REJECTED (temporarily)
// without a live heartbeat (position control, within offboard_loss_timeout_s, PX4's
// COM_OF_LOSS_T); ARM is accepted; trajectory_setpoint is flown only in offboard and
// armed; DO_SET_MODE AUTO/LOITER (Hold) is accepted (the vehicle brakes and holds)
// unless accept_hold is off; when the heartbeat stops for offboard_loss_timeout_s in offboard the peer falls
// back to AUTO_LOITER (the vehicle brakes and holds: sim.command_hold), as PX4's
// COM_OBL_RC_ACT = hold. Not PX4: the vehicle starts hovering at the scenario's start
// (PX4 would take off first) and disarmed it still holds that pose.
// Gust topics (vehicle namespace), what a PX4 does not provide: depth_points (the
// camera), ground_truth and sim_events (evaluation, as gust_sim).
#pragma once

#include <functional>
#include <string>

#include "gust/core/bus.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/msgs/px4_messages.hpp"
#include "gust/sim/simulator.hpp"

namespace gust::px4::testing {

namespace px4m = px4_msgs::msg::dds_;

struct Px4PeerOptions {
  double offboard_loss_timeout_s = 1.0;  // PX4's COM_OF_LOSS_T default
  double status_rate_hz = 5.0;
  double step_rate_hz = 400.0;
  double boot_age_s = 42.0;               // PX4 was up this long when the peer started
  bool esc_status = true;                 // stream esc_status (PX4: only if configured)
  bool accept_hold = true;                // DO_SET_MODE AUTO/LOITER: Hold (false: denied)
};

struct Px4PeerCounters {
  uint64_t heartbeats = 0, setpoints_flown = 0, setpoints_ignored = 0;
  uint64_t mode_accepted = 0, mode_rejected = 0, arm_accepted = 0, offboard_losses = 0, hold_accepted = 0;
};

class Px4Peer {
 public:
  Px4Peer(Bus& bus, const sim::Scenario& scenario, const Px4PeerOptions& options = {},
          std::function<void(const sim::Summary&)> on_finished = {});

  const sim::Simulator& simulator() const { return sim_; }
  bool finished() const { return sim_.finished(); }
  void end_run(const std::string& reason);
  bool wait_for_events_acknowledged(TimeNs timeout) { return event_pub_.wait_for_acknowledgments(timeout); }
  // A pilot's mode switch (RC): PX4 goes to `nav_state` (e.g. AUTO_LOITER: the vehicle holds).
  void pilot_switch(uint8_t nav_state);
  uint8_t nav_state() const { return nav_state_; }
  bool armed() const { return armed_; }
  const Px4PeerCounters& counters() const { return counters_; }
  // The peer's PX4 time (us since boot) at bus time t.
  uint64_t px4_us(TimeNs t) const { return static_cast<uint64_t>((t - boot_) / 1000); }

 private:
  void on_heartbeat(const px4m::OffboardControlMode_& m);
  void on_setpoint(const px4m::TrajectorySetpoint_& m);
  void on_command(const px4m::VehicleCommand_& m);
  void on_step();
  void publish_status();
  void set_nav_state(uint8_t nav, const std::string& why);
  void publish(const sim::SimOutputs& out);
  bool heartbeat_live(TimeNs now) const;

  Bus& bus_;
  Px4PeerOptions options_;
  sim::Simulator sim_;
  TimeNs epoch_;  // simulated time 0 on the bus clock
  TimeNs boot_;   // PX4 time 0 on the bus clock
  std::function<void(const sim::Summary&)> on_finished_;
  bool finished_reported_ = false;
  uint8_t nav_state_;
  bool armed_ = false;
  bool have_heartbeat_ = false;
  TimeNs last_heartbeat_ = 0;
  TimeNs last_status_ = 0;
  Px4PeerCounters counters_;
  uint32_t seq_depth_ = 0, seq_truth_ = 0, seq_event_ = 0;
  uint16_t esc_counter_ = 0;
  Publisher<px4m::VehicleOdometry_> odometry_pub_;
  Publisher<px4m::SensorCombined_> imu_pub_;
  Publisher<px4m::EscStatus_> esc_pub_;
  Publisher<px4m::VehicleStatus_> status_pub_;
  Publisher<px4m::VehicleCommandAck_> ack_pub_;
  Publisher<msg::PointCloud> depth_pub_;
  Publisher<msg::GroundTruth> truth_pub_;
  Publisher<msg::SimEvent> event_pub_;
};

}  // namespace gust::px4::testing

// The whole simulated vehicle in its world: physics (Quadrotor + ForceField), the
// autopilot, sensors, events and run metrics. Time is explicit (integer ns from 0 at the
// start); nothing reads a clock. Same scenario + seed + setpoint sequence (with receive
// times) -> bit-identical outputs, however advance_to() calls are chunked.
//
// Use from a component (lockstep or real time alike):
//   Simulator sim(load_scenario_file(path));
//   on trajectory_setpoint:  sim.set_setpoint(sp, bus.now());   (after the SetpointGuard)
//   on setpoint loss:        sim.command_hold(t, why); later sim.command_land(t, why)
//   (the Simulator itself never times setpoints out: without commands it tracks the
//    last setpoint, i.e. holds where its extrapolation ends)
//   on a timer (e.g. 400 Hz): sim.advance_to(bus.now());
//                            SimOutputs out = sim.take_outputs();  publish each vector
//   (publish poses when their `available` time has come: take_outputs() only returns
//    poses with available <= the advance_to() target, in order.)
//   at the end:              sim.summary().to_json()
#pragma once

#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "gust/sim/autopilot.hpp"
#include "gust/sim/force_field.hpp"
#include "gust/sim/quadrotor.hpp"
#include "gust/sim/scenario.hpp"
#include "gust/sim/sensors.hpp"
#include "gust/sim/world.hpp"

namespace gust::sim {

struct SimEvent {
  enum class Kind {
    kStarted, kCollision, kGoalReached, kTimeout, kFinished, kInfo,
    kTracking,      // the vehicle follows setpoints (first accepted, or accepted again)
    kFailsafeHold,  // setpoint loss: braking to a stop and holding
    kFailsafeLand,  // setpoint loss went on: landing
  };
  Kind kind = Kind::kInfo;
  TimeNs stamp = 0;
  std::string description;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, vehicle position at the event
  int goal_index = -1;                                 // kGoalReached: which goal
  std::string summary_json;                            // kFinished: Summary::to_json()
};
const char* to_string(SimEvent::Kind k);

// Everything sampled since the last take_outputs(), each vector in stamp order.
struct SimOutputs {
  std::vector<ImuSample> imu;
  std::vector<RotorSpeedSample> rotor_speeds;
  std::vector<PoseSample> poses;  // released at their `available` time
  std::vector<DepthCloud> depth;
  std::vector<GroundTruthSample> ground_truth;
  std::vector<SimEvent> events;
};

// Run metrics, accumulated from the start until the run ends (first of: last goal
// reached, collision, landing, time limit).
struct Summary {
  bool success = false;      // goals all reached (or, with no goals, time limit reached) without collision
  bool collision = false;
  bool finished = false;     // the run has ended
  std::string end_reason;    // goal_reached | collision | landed | timeout | interrupted | "" (running)
  int goals_reached = 0;
  int goals_total = 0;
  double time_to_goal_s = std::numeric_limits<double>::quiet_NaN();  // s, last goal reached
  double path_length_m = 0.0;        // sum of |p_k+1 - p_k| over physics steps
  double min_clearance_m = std::numeric_limits<double>::infinity();  // body ellipsoid, per step
  // integral of |a_cmd|^2 dt, m^2/s^3: rectangle rule at the physics step (value at the
  // step start), a_cmd = the autopilot's world commanded acceleration excluding gravity.
  double control_cost = 0.0;
  double max_tracking_error_m = 0.0; // |reference - p| while setpoints are live
  double sim_time_s = 0.0;           // s, run end (or now while running)
  // One-line JSON object with all the fields above (NaN / inf as null).
  std::string to_json() const;
};

class Simulator {
 public:
  // Throws std::invalid_argument if the scenario is inconsistent (the loader checks first).
  explicit Simulator(const Scenario& scenario);

  // A setpoint received at receive_time; it takes effect at the first physics step that
  // starts at or after receive_time. A non-empty `event` is emitted (kTracking) then.
  void set_setpoint(const Setpoint& sp, TimeNs receive_time, const std::string& event = {});
  // Failsafe commands (Autopilot::hold / land) taking effect like a setpoint received at
  // `at`; each emits its event (kFailsafeHold / kFailsafeLand) with `why`.
  void command_hold(TimeNs at, const std::string& why);
  void command_land(TimeNs at, const std::string& why);
  // Touched down after a landing: the vehicle rests on the ground.
  bool landed() const { return cmd_.mode == AutopilotMode::kLanded; }

  // Integrates whole physics steps until time() >= t (so up to one step past t) and
  // buffers every sample with stamp in the stepped interval; samples with stamp (poses:
  // availability) <= t become outputs. Never throws.
  void advance_to(TimeNs t);
  SimOutputs take_outputs();

  Summary summary() const;
  bool finished() const { return finished_; }
  // Ends the run now with `reason` as end_reason (e.g. "interrupted" when the process is
  // stopped by a signal): the FINISHED event with the summary is in the next
  // take_outputs(). No effect once the run has ended.
  void end_run(const std::string& reason);

  TimeNs time() const { return t_; }
  TimeNs step_ns() const { return dt_ns_; }
  const GroundTruthSample& truth() const { return truth_; }
  const QuadrotorState& state() const { return state_; }
  const AutopilotOutput& last_command() const { return cmd_; }
  size_t goal_index() const { return goal_idx_; }
  const Scenario& scenario() const { return scenario_; }
  const World& world() const { return world_; }

 private:
  void step();
  GroundTruthSample make_truth(Clearance* c) const;
  void check_events(const Clearance& c);
  void sample_sensors(const GroundTruthSample& a, const GroundTruthSample& b);
  void emit(SimEvent::Kind kind, const std::string& description, int goal_index = -1);
  void finish(const std::string& reason);
  void release(TimeNs t);

  Scenario scenario_;
  World world_;
  ForceField field_;
  Quadrotor quad_;
  Autopilot autopilot_;
  ImuModel imu_;
  RotorSpeedSensor rotor_sensor_;
  PoseSensor pose_sensor_;
  DepthSensor depth_sensor_;

  TimeNs dt_ns_;
  TimeNs t_ = 0;
  QuadrotorState state_;
  AutopilotOutput cmd_;
  GroundTruthSample truth_;
  struct Command {
    enum class Kind { kTrack, kHold, kLand } kind = Kind::kTrack;
    Setpoint setpoint;  // kTrack
    std::string event;  // emitted when it takes effect ("" for none)
  };
  void queue(TimeNs at, Command c);
  std::deque<std::pair<TimeNs, Command>> commands_;  // ordered by time

  // Next sample index per stream; stamp_k = round(k * 1e9 / rate).
  int64_t k_imu_ = 0, k_rotor_ = 0, k_pose_ = 0, k_depth_ = 0, k_truth_ = 0;
  SimOutputs pending_, ready_;

  bool frozen_ = false;  // collided or landed: the vehicle no longer moves
  bool finished_ = false;
  bool collided_ = false;
  bool timed_out_ = false;
  std::string end_reason_;
  TimeNs end_time_ = 0;
  size_t goal_idx_ = 0;
  double time_to_goal_s_ = std::numeric_limits<double>::quiet_NaN();
  double path_length_ = 0.0;
  double control_cost_ = 0.0;
  double min_clearance_ = std::numeric_limits<double>::infinity();
  double max_tracking_error_ = 0.0;
};

}  // namespace gust::sim

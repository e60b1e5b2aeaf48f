// Faults injected into a closed-loop trial (issue 20's fault campaign). Each fault is a
// hostile or broken peer on the bus while the stack flies: it publishes alongside the
// real components from start_s for duration_s at rate_hz. Deterministic: the injector is
// a timer on the trial's LockstepBus, registered after every component.
//
// File (gust_bench --faults FILE), strict YAML:
//   faults:
//     - name: rogue_setpoints        # unique, the row label
//       kind: rogue_setpoint         # see FaultKind
//       start_s: 3.0                 # s of sim time, >= 0 (default 3)
//       duration_s: 5.0              # s, > 0 (default: to the end)
//       rate_hz: 100                 # (default: the kind's own rate)
//       topic: odometry              # loss, delay: the topic ('*': every sensor-class topic)
//       probability: 0.1             # loss: of each delivery to each component, (0, 1]
//       delay_s: 0.1                 # delay: added latency, (0, 2] s
//       component: nmpc              # freeze, restart: force_estimator | mapping |
//                                    # frontend | corridor | nmpc
// Network and process faults (loss, delay, freeze, restart) act through each component's
// ComponentBus (component_bus.hpp); the others are an extra peer's publications.
#pragma once

#include <string>
#include <vector>

namespace gust::closed_loop {

enum class FaultKind {
  kRogueSetpoint,   // a second trajectory_setpoint writer: zeros (position 0, no thrust), 100 Hz
  kForceOutlier,    // external_force of 1e6 m/s^2 marked valid, with statistics, 20 Hz
  kStrayCorridor,   // a corridor (a 40 m box) for an earlier path_id, and one for a later, 2 Hz
  kBadCorridor,     // the current path's corridor with 0 halfspaces / normals of 1e6, 2 Hz
  kBadOdometry,     // odometry with NaN position or a non-unit quaternion, 100 Hz
  kStaleOdometry,   // odometry 1 s old (the pose of then, stamped then), 100 Hz
  kLoss,            // each delivery of `topic` to each component lost with `probability`
  kDelay,           // `topic` delivered `delay_s` late
  kFreeze,          // `component` stopped for duration_s (default 2 s), as by SIGSTOP
  kRestart,         // `component` killed at start_s and started anew, state lost, after
                    // duration_s (default 0.5 s)
};
const char* to_string(FaultKind k);

struct FaultSpec {
  std::string name;
  FaultKind kind = FaultKind::kRogueSetpoint;
  double start_s = 3.0;
  double duration_s = 1e9;
  double rate_hz = 0.0;  // 0: the kind's default
  std::string topic = "*";    // loss, delay
  double probability = 0.1;   // loss
  double delay_s = 0.1;       // delay, s
  std::string component;      // freeze, restart
};

// The components a freeze or restart may name (the sim is the world, never faulted).
const std::vector<std::string>& faultable_components();

// Throws gust::ConfigError naming the file, the key and the rule.
std::vector<FaultSpec> load_fault_plan(const std::string& file);
std::vector<FaultSpec> load_fault_plan_string(const std::string& yaml, const std::string& origin);

}  // namespace gust::closed_loop

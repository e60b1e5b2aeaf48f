# gust_px4: the PX4 flight-controller interface (uXRCE-DDS). Every key is optional; the
# values below are the defaults (Px4ComponentConfig in
# components/px4/include/gust/px4/px4_component.hpp, docs/hardware.md).
px4_namespace: ""            # PX4's client namespace (UXRCE_DDS_NS): "" -> rt/fmu/..., "px4_1" -> rt/px4_1/fmu/...
accepted_source: nmpc        # the only trajectory_setpoint source_id forwarded to PX4
pose_rate_hz: 50             # at most this many pose_measurement per second from vehicle_odometry, in [0.1, 1000]
status_rate_hz: 2            # offboard_status besides every transition, in [0.1, 50]
# The offboard handshake (gust/px4/offboard_state_machine.hpp).
offboard:
  engage: auto               # auto: ask PX4 for offboard, then arm | manual: a pilot switches, Gust only streams
  px4_timeout_s: 3.0         # s without vehicle_status: PX4 link lost (heartbeat stops), in [0.05, 60]
  setpoint_timeout_s: 0.3    # s without an NMPC setpoint: the heartbeat STOPS (PX4's failsafe takes over), in [0.02, 10]
  stream_before_switch_s: 1.0  # s of heartbeat before asking for offboard, in [0, 60]
  command_retry_s: 0.5       # s between repeated vehicle_command samples, in [0.05, 60]
  heartbeat_rate_hz: 10      # offboard_control_mode rate, in [2, 100] (PX4 needs >= 2 Hz)
# PX4 time (us since boot) -> Gust time, learned from the data (gust/px4/px4_clock.hpp).
clock:
  max_jump_s: 0.5            # a stamp further off the learned offset is dropped, in [0.001, 60]
  relearn_after: 10          # consistent dropped stamps in a row that restart the clock (PX4 rebooted), in [1, 1000]
  drift_ppm: 200             # allowed clock drift, in [0, 10000]
# Conversions and checks (gust/px4/converters.hpp).
convert:
  default_position_sigma: 0.05  # m, when PX4's position_variance is NaN, > 0
  default_attitude_sigma: 0.02  # rad, when orientation_variance is NaN, > 0
  esc_of_rotor: [0, 1, 2, 3]    # esc_status.esc[] index of each Gust rotor (gust/sim/quadrotor.hpp order)
  max_rotor_speed: 5000         # rad/s, an ESC report beyond it is dropped, > 0
# vehicle_command addressing (MAVLink ids).
target:
  system: 1
  component: 1

# gust_sim: the simulated vehicle's own settings (the world, forces and mission are in
# the scenario file, --scenario). Every key is optional; the values below are the defaults
# (SimComponentConfig, SetpointGuardConfig in components/sim/include/gust/sim/).
step_rate_hz: 400            # publish granularity, in [50, 2000]
# What the vehicle flies of trajectory_setpoint, and what it does without it
# (gust/sim/setpoint_guard.hpp). A rejected setpoint is dropped, counted by reason and
# warned about at most once a second; a stream of rejected ones is a lost stream.
setpoint_guard:
  accepted_source: nmpc      # the only TrajectorySetpoint.source_id flown
  setpoint_timeout_s: 0.5    # s without an accepted setpoint -> brake and HOLD, in (0, 10]
  land_timeout_s: 5.0        # s in HOLD -> LAND (descend at the scenario's autopilot.land_speed_mps), in (0, 600]
  max_stamp_lead_s: 0.1      # s a stamp may be ahead of the receive time (future), in [0, 1]
  max_stamp_age_s: 0.3       # s a stamp may be behind it (stale), in (0, 10]
  max_position_jump_m: 1.0   # m from the previous accepted setpoint, while tracking
  max_distance_from_vehicle_m: 3.0  # m from the vehicle
  max_speed_mps: 8.0         # |velocity|
  max_acceleration_mps2: 20.0  # |acceleration|, excluding gravity
  max_yaw_rate_radps: 3.0
  max_tilt_deg: 75.0         # of acceleration + g (must point up) and of the attitude, in (0, 90)
  min_thrust_mps2: 0.0       # mass-normalised thrust, when attitude_valid
  max_thrust_mps2: 30.0
  # geofence: {min: [x, y, z], max: [x, y, z]}   # m, world; absent: the scenario's world
  #                                              # bounds shrunk by the margin (z >= margin)
  geofence_margin_m: 0.3

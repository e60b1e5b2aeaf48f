# gust_nmpc: force-resilient NMPC (SQP-RTI, N = 20 fixed). Every key is optional; the
# values below are the defaults (nmpc_config.hpp; REFERENCE.md has the released ones).
# Costs multiply squared errors.
feed_forward: true         # input / attitude references from the reference acceleration (nmpc_config.hpp)
model:
  drag: 0.33              # 1/s, k_d: drag acceleration -R diag(kd, kd, 0) R^T v
  ts: 0.05                # s, stage length
weights:                  # 15 / 10: the Table I sweep (nmpc_config.hpp, docs/results.md)
  position: 15.0
  yaw: 20.0              # the camera looks along the heading (nmpc_config.hpp)
  velocity: 0.0
  attitude: 0.0           # roll / pitch against the reference's (feed_forward)
  input: 1.0              # or [roll_rate, pitch_rate, yaw_rate, thrust - u_ref]
  rate: 10.0              # on u_k - u_{k-1} minus the reference's change
  terminal_position: 25.0
  terminal_yaw: 20.0
  terminal_velocity: 20.0 # only when the path end is inside the horizon
near_goal:                # replaces `weights` when the path end is inside the horizon
  position: 15.0
  input: 1.5
  rate: 10.0
  terminal_position: 25.0
  terminal_velocity: 20.0
bounds:
  max_euler_rate: 1.5707963267948966   # rad/s (90 deg/s), hard
  min_thrust_g: 0.5                    # mass-normalised thrust in [0.5, 2.0] g, hard
  max_thrust_g: 2.0
  max_velocity: 2.0                    # m/s per axis, soft
  max_tilt: 1.2566370614359172         # rad (0.4 pi), |roll|, |pitch|, soft
penalty:
  corridor: 2000.0        # exact L1 weight of the corridor slacks
  state: 2000.0           # exact L1 weight of the velocity/tilt slacks
frs:
  disturbance_bound: 0.5  # m/s^2, |w_ext|_inf
  initial_radius: 0.06    # m
  body_radius: 0.22       # m
  body_half_height: 0.13  # m
  propagation: exact      # exact | accumulator (released scheme; not an outer bound)
  lqr_state_weight: [20, 20, 20, 4, 4, 4, 1, 1, 1]
  lqr_input_weight: [1, 1, 1, 0.2]
  terminal_iterations: 10
  scale_to_corridor: true # a safe ellipsoid too big for its polytope keeps the body margin + what fits of the FRS
solver:
  qp_max_iterations: 40
  qp_tolerance: 1.0e-6
  sqp_max_iterations: 50
  sqp_tolerance: 1.0e-7
  usable_violation: 0.2   # m
component:                # the gust_nmpc process (nmpc_component_config.hpp)
  control_rate_hz: 20     # one solve per cycle; must equal 1 / model.ts
  setpoint_rate_hz: 100   # trajectory_setpoint, sampled from the latest prediction
  odometry_timeout_s: 0.2 # no solve without odometry received within this
  force_dead_band: 0.5    # m/s^2 per axis: smaller nominal-force components are 0
  force_dead_band_hysteresis: 0.25 # m/s^2: an axis past the band returns to 0 below 0.25
  force_bound: 5.0        # m/s^2 per axis clamp of the nominal force
  force_timeout_s: 1.0    # an external_force older than this is dropped (force 0)
  force_envelope: 9.81    # m/s^2 per axis: a larger estimate is a fault, refused (<= (max_thrust_g - 1) g)
  adaptive_disturbance_bound: true  # FRS bound = the estimator's residual_bound, clamped below
  nominal_within_bound: true        # the model force stays within the FRS bound of the latest estimate
  model_force_band: 0.25            # that band's half-width as a fraction of the bound (0: the estimate itself)
  disturbance_bound_min: 0.3        # m/s^2, floor of the adaptive FRS bound
  disturbance_bound_max: 1.5        # m/s^2, ceiling (and the bound while the force is unknown)
  corridor_wait_s: 0.3    # s a new path flies inside the previous polytopes before braking for its corridor
  replan_reference_distance: 1.0  # m, prediction stage vs its reference sample
  replan_distance_covers_tube: false # true: only beyond what the stage's reachable set explains (off: less safe, results.md)
  max_consecutive_failures: 2     # more failed solves in a row -> replan request
  replan_odometry_distance: 2.0   # m, odometry vs the previous prediction
  setpoint_lead_s: 0.2    # s: setpoint acceleration/attitude/thrust this far ahead (the autopilot's response)
  use_measured_attitude: true    # false: stage-0 roll/pitch = the commanded ones
  cycle_budget_ms: 25.0   # a slower cycle is reported DEGRADED
  use_force_estimate: true  # false: ignore external_force (the force-unaware baseline)

# gust_frontend: kinodynamic A* with the nominal force + the replanning state machine.
# Every key is optional; the values below are the defaults (REFERENCE.md released values
# unless noted). Units SI, world frame z up, forces mass-normalised (m/s^2).
reference_dt: 0.05            # s, spacing of reference_path samples
# Component (gust_frontend process, frontend_component.hpp).
tick_rate_hz: 20.0            # Hz, state machine ticks; a search runs inline in its tick
require_map: true             # no search before the first occupancy_map
odometry_timeout_s: 0.5       # s, no planning when odometry is older (receive time)
hold_deceleration: 1.5        # m/s^2, braking of the HOLD path (fastest axis)
hold_duration_s: 2.0          # s, at rest at the end of the HOLD path
use_force_estimate: true      # false: plan with zero force (the force-unaware baseline)
force_envelope: 9.81          # m/s^2 per axis: larger external_force estimates are faults (2 g thrust - g)
corridor_inflation_radius: 0.12 # m, = corridor.yaml polytope.inflation_radius (clearance rule)
tube_stage: 0                 # nmpc_prediction stage whose safe ellipsoid the search prefers to fit (0: off; 10 = 0.5 s)
tube_max_radius: 0.8          # m, the largest tube clearance asked for (else the check radius)
geofence:                     # m, world: goals outside are refused, paths never leave it
  min: [-10000.0, -10000.0, -10000.0]   # effectively unbounded, but finite
  max: [10000.0, 10000.0, 10000.0]
map_policy:
  unknown_in_window: free     # unknown voxels inside the window (replans cover new obstacles)
  outside_window: occupied    # the search stays inside the map window
  hidden_depth: 0.5          # m, unknown voxels this deep behind a seen surface (from the vehicle) are occupied: an obstacle's unseen back
search:
  input_levels: [-3.0, -1.5, 0.0, 1.5, 3.0]   # m/s^2 per axis of the INPUT (125 primitives)
  force_balance_level: true   # per axis, the interior level nearest -force becomes -force
  tau: 0.5                    # s, primitive duration
  init_durations: 8           # first expansion: the current input for tau * k / 8
  max_vel: 2.0                # m/s per axis
  max_acc: 3.0                # m/s^2 per axis, the input (not input + force)
  time_weight: 10.0           # cost per second of flight
  heuristic_weight: 5.0       # weighted A*
  horizon: 7.5                # m, farther goals get a partial path (clipped to the map window)
  position_resolution: 0.1    # m, node hashing voxel
  velocity_resolution: 0.0    # m/s, 0: position-only hashing
  collision_substeps: 15      # checks per tau
  inflation_radius: 0.3       # m, body radius for collision checks (raised per map if the corridor needs more)
  shot_distance: 3.0          # m, analytic shot tried this close to the goal
  goal_search_radius: 1.0     # m, an occupied goal moves to the nearest free point within this, on the vehicle's side
  yaw_min_speed: 0.2          # m/s, slower: yaw held
  time_budget_ms: 50.0        # ms, wall time per search
  max_expansions: 20000
replan:
  force_dead_band: 0.5        # m/s^2 per axis: smaller components count as 0
  force_dead_band_hysteresis: 0.25 # m/s^2: an axis past the band returns to 0 below 0.25
  force_replan_threshold: 0.5 # m/s^2 per axis change of the nominal from the path's force (or the residual bound if larger)
  force_jump_stop: 10.0       # m/s^2 per axis jump between estimates -> HOLD
  tracking_replan_distance: 1.0   # m, reference vs prediction
  odometry_stop_distance: 2.0     # m, odometry vs prediction -> HOLD
  consumed_fraction: 0.5          # of a path flown ...
  consumed_end_goal_distance: 0.7 # ... while its end is this far from the goal -> replan
  max_nmpc_failures: 2        # more consecutive NMPC failures -> replan
  goal_tolerance: 0.15        # m, when the goal's tolerance is 0
  max_plan_failures: 3        # failed searches in a row -> HOLD
  hold_retry_s: 1.0           # s in HOLD before planning again
  min_replan_interval_s: 0.2  # s between soft-triggered replans
  min_force_replan_interval_s: 2.0  # s between force-triggered replans
  stall_replan_s: 2.0         # s after a goal-reaching path ended without reaching the goal -> replan
  map_check_stride: 1         # check every path sample against a new map (and the polyline between)
  map_check_rate_hz: 20.0     # at most this often

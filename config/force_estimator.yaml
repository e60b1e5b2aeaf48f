# gust_force_estimator: external force (world frame, mass-normalised) and IMU-rate
# odometry from imu, rotor_speeds and pose_measurement. Every key is optional; the values
# below are the defaults (the simulator's hummingbird and sensors). Another vehicle needs
# its own vehicle section (e.g. the payload scenario's 1.13 kg: vehicle: {mass_kg: 1.13}).
#
# Component (ForceEstimatorComponentConfig), top level:
#   odometry_decimation: 1         # [1, 100]: publish odometry every N-th IMU sample
#   thrust_source: rotor_speeds    # rotor_speeds | commanded_setpoint (no ESC telemetry: the
#                                  # NMPC's trajectory_setpoint.thrust; less accurate, docs/hardware.md)
#   commanded_thrust_lead_s: 0.0   # [0, 1]: shift of the setpoint thrust's stamp (0 measured best)
estimator:
  vehicle:
    mass_kg: 0.745                 # nominal mass: forces are per this mass
    thrust_coefficient: 8.54858e-6 # k_f, N/(rad/s)^2 (hover identification: m g / sum w^2)
    drag_coefficient: 0.33         # k_d, 1/s, body-frame rotor drag on vx, vy
  imu:
    rate_hz: 400.0                 # nominal rate (converts the sigmas to densities)
    accel_noise_sigma: 0.08        # m/s^2 per sample
    gyro_noise_sigma: 6.8e-3       # rad/s per sample
    accel_bias_random_walk: 6.0e-3 # m/s^3/sqrt(Hz)
    gyro_bias_random_walk: 4.0e-5  # rad/s^2/sqrt(Hz)
  thrust:
    rate_hz: 100.0                 # nominal rate of rotor_speeds
    noise_sigma: 0.2               # m/s^2 per sample, collective thrust along body z
    lateral_noise_sigma: 0.05      # m/s^2 per sample, body x/y (unmodelled thrust tilt)
  pose:
    position_sigma: 0.01           # m, when a measurement carries no sigma
    attitude_sigma: 0.01           # rad, idem
    timeout_s: 0.15                # s without poses -> pose-less keyframes (degraded)
  window:
    size: 10                       # keyframes
    keyframe_period_s: 0.05        # s, pose-less keyframes while degraded
    min_keyframe_interval_s: 0.02  # s, closer poses are dropped
  force:
    random_walk: 0.2               # m/s^2/sqrt(s)
    huber: 1.0                     # whitened Huber threshold of the walk (0: quadratic)
  init:                            # prior on the first keyframe (v, b_a, b_g, F start at 0)
    position_sigma: 1.0
    attitude_sigma: 0.2
    velocity_sigma: 1.0
    accel_bias_sigma: 0.2
    gyro_bias_sigma: 0.02
    force_sigma: 3.0
  solver:
    max_iterations: 8
    max_solve_time_s: 0.02         # s, Ceres wall-time cap per solve
    trust_region: dogleg           # dogleg | levenberg_marquardt
    repropagate_accel_bias: 0.1    # m/s^2, re-integrate an interval past this bias change
    repropagate_gyro_bias: 0.01    # rad/s
  validity:
    min_keyframes: 10              # keyframes since (re)initialisation
    max_force_sigma: 0.5           # m/s^2, every axis
  input:
    max_imu_gap_s: 0.05            # s, a longer IMU gap resets the window
    max_rotor_gap_s: 0.05          # s, no dynamics factor across a longer rotor gap
    max_rotor_wait_s: 0.03         # s of IMU time a keyframe waits for rotor speeds
    buffer_s: 2.0                  # s of raw samples kept before initialisation
# Force statistics (ForceStatistics): the nominal force planning uses and the per-axis bound
# on the residual |F - nominal| that the NMPC's reachable set covers.
statistics:
  nominal_horizon_s: 2.0           # s, per-axis median of the valid estimates over this horizon
  residual_window_s: 4.0           # s, window of the residual quantile
  residual_quantile: 0.95          # quantile of |F - nominal| in the bound
  sigma_gain: 2.0                  # bound += sigma_gain x the estimate's 1-sigma
  min_samples: 5                   # valid estimates before nominal_valid
  step_threshold: 0.8              # m/s^2: a step moves the estimate by more than this ...
  step_bound_factor: 1.5           # ... and by more than this x the residual bound ...
  step_samples: 4                  # ... on this many consecutive keyframes: restart the nominal
  max_gap_s: 1.0                   # s without a valid estimate: restart the statistics

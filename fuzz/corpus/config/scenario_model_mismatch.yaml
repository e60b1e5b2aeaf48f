# model_mismatch: a vehicle that differs from its model, in wind (issue 16).
#
# The walled corridor of wind_corridor (walls at y = +-1.1 m for x in [5.5, 11.5]) with a
# (0, 1.5, 0) m/s^2 wind and OU turbulence (sigma 0.4 m/s^2, tau 0.8 s), flown by a
# vehicle whose
#   - thrust coefficient is 7 % below the model's (the autopilot mixes with the model:
#     about 0.7 m/s^2 of missing thrust, seen as a downward force),
#   - rotor drag is 0.45 1/s against the model's 0.33,
#   - motors are twice as slow (time constants 25 / 50 ms against 12.5 / 25 ms),
#   - pose measurements arrive 40 ms late with 3x the noise the estimator assumes.
# `vehicle_model` is what the stack is configured with (estimator, autopilot mixer).
name: model_mismatch
seed: 61
time_limit_s: 60
world:
  min: [-3, -6, -1]
  max: [22, 6, 4]
  ground: true
obstacles:
  - {type: cylinder, center: [2.5, 1.6], radius: 0.3, z_min: 0, z_max: 4}
  - {type: wall, from: [5.5, 1.1], to: [11.5, 1.1], thickness: 0.2, height: 4.0}
  - {type: wall, from: [5.5, -1.1], to: [11.5, -1.1], thickness: 0.2, height: 4.0}
  - {type: box, min: [14.5, 1.0, 0], max: [15.5, 6.0, 4]}
  - {type: box, min: [14.5, -6.0, 0], max: [15.5, -0.9, 4]}
forces:
  zones:
    - name: wind
      min: [5, -6, -1]
      max: [12, 6, 4]
      force: [0, 1.5, 0]
      ramp_s: 0.5
      gust:
        turbulence_sigma: [0.4, 0.4, 0.2]
        turbulence_tau_s: 0.8
vehicle:
  thrust_coefficient: 7.95e-6
  drag_coefficient: 0.45
  motor_time_constant_up_s: 0.025
  motor_time_constant_down_s: 0.05
vehicle_model:
  thrust_coefficient: 8.54858e-6
  drag_coefficient: 0.33
  motor_time_constant_up_s: 0.0125
  motor_time_constant_down_s: 0.025
sensors:
  pose:
    latency_s: 0.04
    position_sigma: 0.03
    attitude_sigma: 0.015
start:
  position: [0, 0, 1.2]
  yaw_deg: 0
goals:
  - position: [18, 0, 1.2]

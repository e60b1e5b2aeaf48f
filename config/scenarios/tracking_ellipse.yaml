# tracking_ellipse: track a given elliptical path partly inside a wind zone (Table I of
# the seed paper).
#
# The reference (under `reference:`, see gust::sim::ellipse_setpoint) is an ellipse
# centred at (0, 0, 1.5) with semi-axes 4 m (x) and 2.5 m (y), flown counter-clockwise
# from (4, 0, 1.5) at a mean 1.5 m/s for one lap, ramping in and out over 2 s, starting at
# t = 1 s (15.8 s of motion; the paper's run took 14.89 s). The run ends at the time limit
# (no goals); the reference is at rest at its start point again from t = 16.8 s. The zone `wind` covers x >= 1.5, i.e. the right part of
# the ellipse, and pushes along +y with 1.5 m/s^2 (the paper's first row; benches set
# 2.5 for the second). No obstacles: the figures are tracking error and control cost.
name: tracking_ellipse
seed: 3
time_limit_s: 18
world:
  min: [-8, -7, -1]
  max: [8, 7, 4]
  ground: true
forces:
  zones:
    - name: wind
      min: [1.5, -7, -1]
      max: [8, 7, 4]
      force: [0, 1.5, 0]
      ramp_s: 0.5
reference:
  type: ellipse
  center: [0, 0, 1.5]
  semi_axes: [4.0, 2.5]
  speed: 1.5
  ramp_s: 2.0
  laps: 1
  start_s: 1.0
start:
  position: [4, 0, 1.5]
  yaw_deg: 90

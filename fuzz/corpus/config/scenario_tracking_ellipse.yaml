# tracking_ellipse: track a given elliptical path partly inside a wind zone (Table I of
# the seed paper).
#
# The reference (under `reference:`, see gust::sim::ellipse_setpoint) is an ellipse
# centred at (0, 0, 1.5) with semi-axes 4 m (x) and 2.5 m (y), flown counter-clockwise
# from (4, 0, 1.5) at a mean 1.5 m/s for one lap, ramping in and out over 2 s, starting at
# t = 1 s (15.8 s of motion; the paper's run took 14.89 s). The run ends at the time limit
# (no goals); the reference is at rest at its start point again from t = 16.8 s. The zone `wind` covers x >= 1.5, i.e. the right part of
# the ellipse, and pushes along +y with 1.5 m/s^2 (the paper's first row; benches set
# 2.5 for the second). Walls flank the path where the wind pushes it toward them: outside
# the upper-right arc (the wind pushes outward there) and inside the lower-right arc (it
# pushes inward), 1.0 m from the path, so the body ellipsoid (r 0.22 m) has under 0.7 m
# to spare on the blown side: being blown off the path collides, as in the paper's test.
name: tracking_ellipse
seed: 3
time_limit_s: 18
world:
  min: [-8, -7, -1]
  max: [8, 7, 4]
  ground: true
obstacles:
  # outside the upper-right arc (theta 5..65 deg), 1.0 m out
  - {type: wall, from: [4.98, 0.36], to: [4.43, 1.65], thickness: 0.2, height: 3.5}
  - {type: wall, from: [4.43, 1.65], to: [3.36, 2.62], thickness: 0.2, height: 3.5}
  - {type: wall, from: [3.36, 2.62], to: [1.97, 3.23], thickness: 0.2, height: 3.5}
  # inside the lower-right arc (theta 295..355 deg), 1.0 m in
  - {type: wall, from: [1.41, -1.31], to: [2.3, -0.92], thickness: 0.2, height: 3.5}
  - {type: wall, from: [2.3, -0.92], to: [2.82, -0.46], thickness: 0.2, height: 3.5}
  - {type: wall, from: [2.82, -0.46], to: [2.99, -0.08], thickness: 0.2, height: 3.5}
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

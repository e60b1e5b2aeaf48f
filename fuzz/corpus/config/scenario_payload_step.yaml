# payload_step: a payload hooked on mid-flight (issue 16), as a force step along -z.
#
# Start (0, 0, 1.2), goal (16, 0, 1.5), boxes to weave between and a low beam to pass
# under. At t = 6 s (mid-flight) the zone `payload` (the whole world) switches on a
# (0, 0, -1.65) m/s^2 step at once: the paper's 0.19 kg bottle on a 1.13 kg vehicle. The
# autopilot does not know it; the estimator must move its nominal force within a few
# keyframes (step detection), not after its whole averaging horizon. Seeds change the
# noise.
name: payload_step
seed: 51
time_limit_s: 50
world:
  min: [-3, -5, -1]
  max: [19, 5, 4]
  ground: true
obstacles:
  - {type: box, min: [3.5, 0.7, 0], max: [4.5, 5, 4]}
  - {type: box, min: [6.5, -5, 0], max: [7.5, -0.7, 4]}
  - {type: box, min: [9.5, -5, 2.3], max: [10.5, 5, 4]}
  - {type: box, min: [12.5, 0.7, 0], max: [13.5, 5, 4]}
forces:
  zones:
    - name: payload
      min: [-3, -5, -1]
      max: [19, 5, 4]
      force: [0, 0, -1.65]
      ramp_s: 0.0
      active_from_s: 6.0
start:
  position: [0, 0, 1.2]
  yaw_deg: 0
goals:
  - position: [16, 0, 1.5]

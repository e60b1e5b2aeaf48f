# payload: an unmodelled 0.19 kg payload on the 1.13 kg real vehicle of the seed paper.
#
# The vehicle's nominal mass is 1.13 kg (what the autopilot and the estimators believe;
# inertia scaled from the default by the mass ratio) and it carries 0.19 kg more, so at
# hover a nominal-mass model sees an external force of -0.19 * 9.81 / 1.13 = -1.65 m/s^2
# along z (ground truth reports exactly that equivalent force). The plain autopilot sags
# below its setpoint; the observer variant should not. Start (0, 0, 1.2), goal
# (10, 0, 1.5) past two boxes.
name: payload
seed: 5
time_limit_s: 40
world:
  min: [-3, -5, -1]
  max: [14, 5, 4]
  ground: true
obstacles:
  - {type: box, min: [4, 0.8, 0], max: [5, 2.5, 2.5]}
  - {type: box, min: [6.5, -2.5, 0], max: [7.5, -0.8, 2.5]}
vehicle:
  mass_kg: 1.13
  inertia_kgm2: [0.0106, 0.0106, 0.0182]
forces:
  payload:
    mass_kg: 0.19
start:
  position: [0, 0, 1.2]
  yaw_deg: 0
goals:
  - position: [10, 0, 1.5]

# wind_shear: the wind reverses along a walled corridor (issue 16).
#
# Start (0, 0, 1.2), goal (20, 0, 1.2). Walls at y = +-1.1 m line x in [4, 16]. The zone
# `wind` (x in [3, 9.5]) pushes along +y with 1.8 m/s^2, the zone `shear` (x in [9.5, 17])
# along -y with 1.8 m/s^2, both with light OU turbulence (sigma 0.3 m/s^2, tau 1 s): at
# x = 9.5 the force steps by 3.6 m/s^2 between the walls, toward the wall the vehicle was
# just pushed away from. The estimator has to see the reversal as a step, not as
# turbulence. Seeds change the turbulence and the noise.
name: wind_shear
seed: 41
time_limit_s: 60
world:
  min: [-3, -6, -1]
  max: [23, 6, 4]
  ground: true
obstacles:
  - {type: wall, from: [4, 1.1], to: [16, 1.1], thickness: 0.2, height: 4.0}
  - {type: wall, from: [4, -1.1], to: [16, -1.1], thickness: 0.2, height: 4.0}
forces:
  zones:
    - name: wind
      min: [3, -6, -1]
      max: [9.5, 6, 4]
      force: [0, 1.8, 0]
      ramp_s: 0.5
      gust:
        turbulence_sigma: [0.3, 0.3, 0.1]
        turbulence_tau_s: 1.0
    - name: shear
      min: [9.5, -6, -1]
      max: [17, 6, 4]
      force: [0, -1.8, 0]
      ramp_s: 0.5
      gust:
        turbulence_sigma: [0.3, 0.3, 0.1]
        turbulence_tau_s: 1.0
start:
  position: [0, 0, 1.2]
  yaw_deg: 0
goals:
  - position: [20, 0, 1.2]

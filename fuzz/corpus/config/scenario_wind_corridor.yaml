# wind_corridor: a wind zone lying across the way to the goal, with walls on both sides
# (after Fig. 5(b) of the seed paper).
#
# Start (0, 0, 1.2), goal (18, 0, 1.2), 18 m apart. The zone named `wind` spans
# x in [5, 12] across the whole width and pushes along +y; through it the way is a
# corridor between two walls at y = +-1.1 m (x in [5.5, 11.5]), so being pushed sideways
# is dangerous: the body ellipsoid (r 0.22 m) has under 0.9 m to each wall. Pillars
# before and a gate after the corridor make the approach and the exit non-trivial, and
# two seeded trees between the corridor's exit and the gate (x in [12.9, 13.6]) change
# the exit with every seed (the scenario seed or a bench's seed override).
#
# The zone force is the parameter benches override (Table II of the paper uses
# (0, 0.5, 0), (0, 1, 0), (2, 1, 0), (0, 2, 0) m/s^2): find it with
# gust::sim::find_zone(&scenario, "wind") and set `force`. It ramps in over 0.5 s from
# the sim start.
name: wind_corridor
seed: 7
time_limit_s: 60
world:
  min: [-3, -6, -1]
  max: [22, 6, 4]
  ground: true
obstacles:
  - {type: cylinder, center: [2.5, 1.6], radius: 0.3, z_min: 0, z_max: 3.5}
  - {type: cylinder, center: [2.8, -1.9], radius: 0.35, z_min: 0, z_max: 3.5}
  - {type: wall, from: [5.5, 1.1], to: [11.5, 1.1], thickness: 0.2, height: 3.5}
  - {type: wall, from: [5.5, -1.1], to: [11.5, -1.1], thickness: 0.2, height: 3.5}
  - {type: box, min: [14.5, 1.0, 0], max: [15.5, 4.0, 3.5]}
  - {type: box, min: [14.5, -4.0, 0], max: [15.5, -0.9, 3.5]}
forest:
  count: 2
  radius_min_m: 0.15
  radius_max_m: 0.3
  height_m: 3.5
  region_min: [12.9, -3.0]
  region_max: [13.6, 3.0]
  min_gap_m: 1.0
  keep_out_m: 1.5
forces:
  zones:
    - name: wind
      min: [5, -6, -1]
      max: [12, 6, 4]
      force: [0, 1.0, 0]
      ramp_s: 0.5
start:
  position: [0, 0, 1.2]
  yaw_deg: 0
goals:
  - position: [18, 0, 1.2]

# hover: the vehicle holds its start pose in still air.
#
# Purpose: baseline for the physics/autopilot checks and the sim-speed figure
# (realtime_factor). No obstacles and no forces; the ground plane is on, so the depth
# camera sees the floor ahead. No goals: the run succeeds if nothing is hit before the
# time limit. Defaults everywhere else (0.745 kg hummingbird-like vehicle, plain
# autopilot, default sensor noise; see components/sim/include/gust/sim/*.hpp).
name: hover
seed: 1
time_limit_s: 20
world:
  min: [-10, -10, -1]
  max: [10, 10, 5]
  ground: true
start:
  position: [0, 0, 1.2]
  yaw_deg: 0

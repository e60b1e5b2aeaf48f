# gust_corridor: convex obstacle-free polytopes covering the reference path.
# Every key is optional; the values below are the defaults (CorridorOptions / PolytopeOptions).
seed_length: 1.0          # m, longest path length one seed segment covers
reuse_margin: 0.1         # m, a path sample stays on a polytope while this far inside it
chord_tolerance: 0.05     # m, path samples inside a seed may leave its chord by this much
max_polytopes: 200        # per corridor
grid_cell: 0.5            # m, bucket size of the obstacle point grid
require_map: true         # no corridor before the first occupancy_map (never from the boxes alone)
map_policy:
  hidden_depth: 0.5       # m, unknown voxels this deep behind a seen surface (from the vehicle) are obstacles: an obstacle's unseen back
polytope:
  box_half_extent: [2.0, 2.0, 1.0]  # m, local box around the seed (points cropped to it)
  inflation_radius: 0.12  # m, obstacles keep this distance from every polytope: the voxel's half diagonal
                          # (0.087 at 0.1 m) + depth noise; the NMPC keeps the body (+ reachable set) inside
  max_halfspaces: 30      # box faces included
  metric: inertia         # inertia | mvie: ellipsoid that steers each separation round
  inertia_powers: [0.75, 0.5, 1.0]  # inertia: semi-axis powers, the next one on a stall
  max_iterations: 16      # separation rounds (mvie: each followed by an MVIE solve)
  convergence_tolerance: 0.01  # inertia: a round growing the volume less is a stall; mvie: stop
  seed_margin: 0.02       # m, every halfspace keeps the seed this far inside (less if tighter)
  mvie_tolerance: 0.01    # MVIE optimality gap, log-det units (1 % ellipsoid volume)
  initial_ellipsoid: thin # thin | clearance: metric of the first round
  final_mvie: false       # solve the MVIE of the final polytope too

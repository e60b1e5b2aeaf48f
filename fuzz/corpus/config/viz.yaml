# gust_viz scene thinning (gust::viz::SceneOptions). Every key is optional; these are the
# defaults. Rates are the most updates per second the page receives per channel (always of
# the newest state); inputs arrive faster (map 10 Hz, prediction 20 Hz, ground truth 100 Hz).
map_hz: 2.0             # occupied voxels: the heaviest update
pose_hz: 30.0           # vehicle pose, a_cmd, true force, clearance
trail_hz: 5.0           # the whole trail
prediction_hz: 15.0     # NMPC horizon with the safe ellipsoids
corridor_hz: 5.0
path_hz: 5.0
force_hz: 10.0          # estimated vs true force
status_hz: 10.0         # FSM state, sim events, wind zones
trail_max_points: 2000  # oldest dropped beyond this
trail_min_spacing_m: 0.05
max_voxels: 40000       # beyond this, the voxels nearest the vehicle are drawn
events_kept: 20
path_max_points: 2000   # longer paths are subsampled (both ends kept)
polytope_clip_m: 50.0   # corridor polytopes are clipped to +- this box (guards malformed ones)

# gust_mapping: OctoMap occupancy from depth_points, published as occupancy_map.
# Every key is optional; the values below are the defaults.
max_publish_rate_hz: 10.0   # Hz, at most this many maps per second
heartbeat_s: 1.0            # s, republish an unchanged map this often
map:
  resolution: 0.1           # m, voxel edge
  min_range: 0.1            # m, closer points dropped
  max_range: 6.0            # m, farther points only clear free space
  max_clearing_range: 6.0   # m
  prob_hit: 0.7
  prob_miss: 0.4
  clamp_min: 0.12
  clamp_max: 0.97
  window_half_extent: [6.0, 6.0, 3.0]   # m, local window around the vehicle
  prune_outside_window: true
  prune_margin: 1.0         # m

# gust_mapping: OctoMap occupancy from depth_points, published as occupancy_map.
# Every key is optional; the values below are the defaults.
max_publish_rate_hz: 10.0   # Hz, at most this many maps per second
heartbeat_s: 1.0            # s, republish an unchanged map this often
# The map across restarts: every state_period_s the whole map is written to state_file
# (atomically: FILE.tmp, then renamed); a restarted gust_mapping continues from it when its
# last scan is at most state_max_age_s old by the bus clock (else it starts empty and says
# why). "" = off. gust_mapping --state-file FILE overrides it.
state_file: ""
state_period_s: 1.0         # s, in [0.1, 60]
state_max_age_s: 5.0        # s, in [0.1, 3600], at least state_period_s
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

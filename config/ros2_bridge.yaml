# gust_ros2_bridge: standard ROS 2 messages <-> Gust topics, without ROS (docs/ros2.md).
# Every key is optional; the values below are the defaults (Ros2BridgeConfig). Unknown keys
# are an error.
world_frame_id: map         # Gust's world (ENU, z up) under its ROS 2 name: outputs carry it, inputs must
body_frame_id: base_link    # Gust's body (FLU: x forward, y left, z up): nav_msgs/Odometry's child_frame_id
topics:                     # absolute ROS 2 topic names ("" turns one off); on the wire "rt/<name>"
  point_cloud: /camera/depth/color/points   # sensor_msgs/PointCloud2 in -> depth_points
  imu: /imu                                 # sensor_msgs/Imu in -> imu
  odometry: /vio/odometry                   # nav_msgs/Odometry in (a VIO) -> pose_measurement
  goal: /goal_pose                          # geometry_msgs/PoseStamped in (rviz2's 2D Goal Pose) -> goal
  path: /gust/reference_path                # reference_path -> nav_msgs/Path out
  markers: /gust/markers                    # corridor + nmpc_prediction -> visualization_msgs/MarkerArray out
camera:                     # the depth camera of point_cloud (no tf: fixed extrinsics)
  frame_id: camera_depth_optical_frame      # the clouds' frame_id (others are dropped)
  optical: true             # points in an optical frame (z forward, x right, y down); false: x forward, z up
  position_in_body: [0.1, 0.0, 0.0]         # m, the camera origin in the body frame
  orientation_in_body: [1.0, 0.0, 0.0, 0.0] # [w, x, y, z], the camera's forward-looking frame (x forward) in the body
  pose_source: ros_odometry # ros_odometry (topics.odometry) | gust_odometry (gust_force_estimator's odometry)
  max_pose_gap_s: 0.1       # s, a cloud is posed only between poses at most this far apart (or this soon after the last)
imu:
  frame_id: base_link       # the Imu messages' frame_id (others are dropped)
  orientation_in_body: [1.0, 0.0, 0.0, 0.0] # [w, x, y, z], the IMU axes in the body frame (no lever arm)
odometry:                   # sigmas of pose_measurement when the covariance says "unknown" (all zero / negative)
  default_position_sigma: 0.02   # m
  default_attitude_sigma: 0.02   # rad
goal:
  use_yaw: true             # the goal's heading from the PoseStamped orientation
  tolerance: 0.0            # m, 0: the planner's default
  first_id: 1               # goal ids count up from here
markers:
  line_width: 0.03          # m, corridor edges and the prediction line
  polytope_clip_half_extent: 25.0  # m, what is drawn of a polytope: its seed's box grown by this

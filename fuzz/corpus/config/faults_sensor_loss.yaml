
# Issue 20's loss target: 10 % of every sensor-class delivery (imu, depth_points, odometry)
# lost, to each component independently, for the whole flight:
#   gust_bench --scenario config/scenarios/<class>.yaml --faults config/faults/sensor_loss.yaml --seeds 20
faults:
  - {name: sensor_loss_10, kind: loss, topic: "*", probability: 0.1, start_s: 0.0}

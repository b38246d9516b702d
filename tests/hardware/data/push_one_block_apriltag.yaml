# The closed-loop test problem tracked by the simulated AprilTag camera from under the
# table: 0.3 m below the workspace, 1280 x 960 at 1000 px (the tag 68 px, its white
# border 8 px; at 34 px a fence next to the tag biases its yaw by about 1 degree).
base: ../../systems/rearrangement/data/push_one_block_run.yaml
pose_source: !AprilTagCamera
  X_WC: {translation: [0, 0, -0.3]}
  width: 1280
  height: 960
  focal_length: 1000
  rate_hz: 10
  latency: 0.1

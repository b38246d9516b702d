# The closed-loop test problem tracked by the simulated AprilTag camera from under the
# table: 0.3 m below the workspace, a small image for speed.
base: ../../systems/rearrangement/data/push_one_block_run.yaml
pose_source: !AprilTagCamera
  X_WC: {translation: [0, 0, -0.3]}
  width: 640
  height: 480
  focal_length: 500
  rate_hz: 10
  latency: 0.1

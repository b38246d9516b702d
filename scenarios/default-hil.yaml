# The planned pull (default.yaml) on real hardware, with the devices of
# straight_pull-hil.yaml. Against the emulators:
#   primitives emulate default
#   primitives run default-hil      # about 16 s of planning first, the robot held meanwhile
base: default.yaml
name: default-hil

arm_driver: !EgmAbbDriver
  model_name: abb_irb140
  listen: 127.0.0.1:6510
  joint_margin_deg: 1.0
  speed_fraction: 0.25
  feedback_timeout: 0.05
  startup_timeout: 10.0

pose_source: !NatNetOptiTrack
  server: 127.0.0.1
  command_port: 1510
  bodies: {rectangle: 1}
  up_axis: y
  max_mean_error: 0.002
  startup_timeout: 5.0

simulator_config:
  target_realtime_rate: 1.0

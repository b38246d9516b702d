# The straight pull on real hardware: the ABB IRB 140 over EGM and OptiTrack Motive over
# NatNet (README_hardware.md). Try it against the emulators first, in two terminals:
#   primitives emulate straight_pull
#   primitives run straight_pull-hil
# The plant only draws the measured arm (it touches nothing) and gives the kinematics; the
# Diagram runs in real time.
base: straight_pull.yaml
name: straight_pull-hil

arm_driver: !EgmAbbDriver
  model_name: abb_irb140
  listen: 127.0.0.1:6510       # the controller's UDPUC device sends here
  joint_margin_deg: 1.0        # targets stay 1 degree inside the model's limits
  speed_fraction: 0.25         # at most 25% of the IRB 140's rated joint speeds
  feedback_timeout: 0.05       # older feedback: hold and stop the run
  startup_timeout: 10.0        # wait this long for the controller at start (else exit 2)

pose_source: !NatNetOptiTrack
  server: 127.0.0.1            # Motive's address
  command_port: 1510
  bodies: {rectangle: 1}       # plant body -> Motive rigid body streaming id
  up_axis: y                   # Motive's default
  max_mean_error: 0.002
  startup_timeout: 5.0

simulator_config:
  target_realtime_rate: 1.0

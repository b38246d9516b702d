# A straight pull: the ABB IRB 140 lowers its conical finger into
# a hole of the acrylic rectangle and pulls it 15 cm along a straight line on the table
# (thesis section 2.6.2). Every field is documented in systems/scenario.py (Scenario) and
# in the config classes it names.
name: straight_pull

directives:
- add_model:
    name: abb_irb140
    file: package://primitives/abb_irb140/abb_irb140.sdf
    # The finger points straight down: joint_5 = pi/2 - joint_2 - joint_3.
    default_joint_positions:
      joint_1: [0.0]
      joint_2: [0.3]
      joint_3: [0.2]
      joint_4: [0.0]
      joint_5: [1.0707963]
      joint_6: [0.0]
- add_weld:
    parent: world
    child: abb_irb140::base_link
# The table top lies 0.3325 m above the robot base, so that the flange at the thesis'
# contact height (0.435 m) holds the 0.100 m finger's tip 2.5 mm above the table.
- add_model:
    name: table
    file: package://primitives/table/table.sdf
- add_weld:
    parent: world
    child: table::table
    X_PC:
      translation: [0.55, 0.10, 0.3325]
- add_model:
    name: rectangle
    file: package://primitives/rectangle/acrylic_rectangle.sdf
    default_free_body_pose:
      rectangle:
        translation: [0.50, 0.05, 0.335675]
        rotation: !Rpy { deg: [0.0, 0.0, 0.0] }

plant_config:
  time_step: 0.002
  contact_model: hydroelastic_with_fallback
  discrete_contact_approximation: sap

arm_driver:
  model_name: abb_irb140
  kp: 40000.0
  kd: 2000.0

pose_source:
  bodies: [rectangle]
  rate_hz: 120.0
  latency: 0.01
  position_noise: 0.0005
  yaw_noise: 0.002
  dropout_probability: 0.02   # seed: unset, so the scenario's random_seed

task:
  body: rectangle
  hole: hole_0
  direction_deg: 90.0
  distance: 0.15
  speed: 0.025
  # Plan from the mean of 30 distinct poses (about 0.3 s): one pose's 0.5 mm noise shifts
  # the whole pull (benchmarks/hardware_loop.py).
  pose_samples: 30

simulation_duration: 20.0

visualization:
  publish_period: 0.02
  publish_contacts: false

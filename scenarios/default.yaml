# The default scenario of `primitives run`, the pulling experiment of thesis section 2.6.2
# (see benchmarks/pulling_experiment.py for its 80 trials): the rectangle, standing on random pads
# (its true pressure distribution, unknown to the planner), is pulled to a goal pose along
# a convergent path that the DDP planner finds over the eight holes, with bounds for the
# pressure class of at least 25% of the support in contact (U = 4/N).
base: straight_pull.yaml
name: default

directives:
- add_model:
    name: abb_irb140
    file: package://primitives/abb_irb140/abb_irb140.sdf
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
        translation: [0.48, 0.02, 0.335675]
        rotation: !Rpy { deg: [0.0, 0.0, 30.0] }

support_pads:
- {body: rectangle, count: 4, size: 0.016, seed: 0}

task: !PlannedPull
  body: rectangle
  goal: [0.60, 0.22, 120.0]
  contact_fraction: 0.25
  speed: 0.025

simulation_duration: 60.0

# Thesis Arm-Box (section 4.8): a 7-DoF arm on a fixed pedestal whose fingertip (a sphere of
# radius 0.02 m) touches the top of a 0.5 m box resting on the ground: 7 + 6 = 13 DoF, 1 + 4
# contacts. Pose from models/contact_modes/generate_models.py.
tangent_planes: 2
directives:
- add_model:
    name: arm
    file: package://primitives/contact_modes/arm.sdf
    default_joint_positions:
      joint2: [0.6]
      joint4: [1.4]
      joint6: [1.1415926535897931]
- add_weld: {parent: world, child: arm::base, X_PC: {translation: [0, 0, 0.1663244886549856]}}
- add_model:
    name: box
    file: package://primitives/contact_modes/arm_box.sdf
    default_free_body_pose: {box: {translation: [0.5895759600882868, 0, 0.25]}}
- add_model: {name: ground, file: package://primitives/contact_modes/slab.sdf}
- add_weld: {parent: world, child: ground::slab, X_PC: {translation: [0, 0, -0.5]}}

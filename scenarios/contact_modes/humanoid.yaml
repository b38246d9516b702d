# Thesis Humanoid (section 4.8): floating pelvis, two 3-DoF arms and two 6-DoF legs (24 DoF)
# standing with knees bent (hip pitch -0.3, knee 0.6, ankle pitch -0.3: feet flat), two
# contacts (heel and toe spheres) under each foot. Pose from generate_models.py.
tangent_planes: 2
directives:
- add_model:
    name: humanoid
    file: package://primitives/contact_modes/humanoid.sdf
    default_free_body_pose: {pelvis: {translation: [0, 0, 0.9342691913004849]}}
    default_joint_positions:
      left_leg_hip_pitch: [-0.3]
      right_leg_hip_pitch: [-0.3]
      left_leg_knee: [0.6]
      right_leg_knee: [0.6]
      left_leg_ankle_pitch: [-0.3]
      right_leg_ankle_pitch: [-0.3]
      left_arm_shoulder_pitch: [0.3]
      right_arm_shoulder_pitch: [-0.2]
      left_arm_elbow: [-0.5]
      right_arm_elbow: [-0.4]
- add_model: {name: ground, file: package://primitives/contact_modes/slab.sdf}
- add_weld: {parent: world, child: ground::slab, X_PC: {translation: [0, 0, -0.5]}}

# Thesis Quadruped (section 4.8): floating trunk and four 3-DoF legs (18 DoF) standing on
# point feet (spheres of radius 0.02 m). Standing pose from models/contact_modes/
# generate_models.py: hip pitch pi/3, knee -2 pi/3, trunk height 2 * 0.25 cos(pi/3) + 0.02.
tangent_planes: 2
directives:
- add_model:
    name: quadruped
    file: package://primitives/contact_modes/quadruped.sdf
    default_free_body_pose: {trunk: {translation: [0, 0, 0.2700000000000001]}}
    default_joint_positions:
      fl_hip_pitch: [1.0471975511965976]
      fr_hip_pitch: [1.0471975511965976]
      hl_hip_pitch: [1.0471975511965976]
      hr_hip_pitch: [1.0471975511965976]
      fl_knee: [-2.0943951023931953]
      fr_knee: [-2.0943951023931953]
      hl_knee: [-2.0943951023931953]
      hr_knee: [-2.0943951023931953]
- add_model: {name: ground, file: package://primitives/contact_modes/slab.sdf}
- add_weld: {parent: world, child: ground::slab, X_PC: {translation: [0, 0, -0.5]}}

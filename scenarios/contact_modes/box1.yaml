# Thesis Box-1 (section 4.8): a unit cube resting on the ground; Drake finds its 4 bottom
# corners as contacts. 10 cs-modes and 196 modes with k = 2 (issue 3, thesis section 5.6.1).
tangent_planes: 2
directives:
- add_model:
    name: cube
    file: package://primitives/contact_modes/cube.sdf
    default_free_body_pose: {cube: {translation: [0, 0, 0]}}
- add_model: {name: ground, file: package://primitives/contact_modes/slab.sdf}
- add_weld: {parent: world, child: ground::slab, X_PC: {translation: [0, 0, -1.0]}}

# Thesis Box-3 (section 4.8): a unit cube in a corner of the ground and two walls (12 corner
# contacts). 136 cs-modes (a public implementation reports 190) and 136 modes with k = 2.
tangent_planes: 2
directives:
- add_model:
    name: cube
    file: package://primitives/contact_modes/cube.sdf
    default_free_body_pose: {cube: {translation: [0, 0, 0]}}
- add_model: {name: ground, file: package://primitives/contact_modes/slab.sdf}
- add_weld: {parent: world, child: ground::slab, X_PC: {translation: [0, 0, -1.0]}}
- add_model: {name: wall_x, file: package://primitives/contact_modes/slab.sdf}
- add_weld:
    parent: world
    child: wall_x::slab
    X_PC: {translation: [-1.0, 0, 0], rotation: !Rpy {deg: [0, 90, 0]}}
- add_model: {name: wall_y, file: package://primitives/contact_modes/slab.sdf}
- add_weld:
    parent: world
    child: wall_y::slab
    X_PC: {translation: [0, -1.0, 0], rotation: !Rpy {deg: [90, 0, 0]}}

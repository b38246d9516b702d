# Thesis section 5.6.1, Box 1 + Palm Z: unit cube (body origin at its centre, the centre
# of mass), mass 1, environment contacts at the corners of the faces on the ground (and the
# wall at -X for Box 2); manipulator contacts 'following' the object. Unstated parameters:
# mu_env 0.3 (ground and wall), mu_manipulator 0.8, no normal-force limit
# (force_max omitted), k = 2 tangent planes. Twist [v; w] at the body origin.
# Must equal planning.primitives.cases3d.case('box1_palm_z').
dimension: 3
tangent_planes: 2
mass: 1.0
gravity: [0, 0, -9.81]
contacts:
- {point: [-0.5, -0.5, -0.5], normal: [0, 0, 1], kind: environment, friction: 0.3}
- {point: [-0.5, 0.5, -0.5], normal: [0, 0, 1], kind: environment, friction: 0.3}
- {point: [0.5, -0.5, -0.5], normal: [0, 0, 1], kind: environment, friction: 0.3}
- {point: [0.5, 0.5, -0.5], normal: [0, 0, 1], kind: environment, friction: 0.3}
- {point: [-0.4, -0.4, 0.5], normal: [0, 0, -1], kind: manipulator, friction: 0.8}
- {point: [-0.4, 0.4, 0.5], normal: [0, 0, -1], kind: manipulator, friction: 0.8}
- {point: [0.4, -0.4, 0.5], normal: [0, 0, -1], kind: manipulator, friction: 0.8}
- {point: [0.4, 0.4, 0.5], normal: [0, 0, -1], kind: manipulator, friction: 0.8}

# Box-1 as contacts on one rigid body: the 4 bottom corners of a unit cube centred at the
# body origin, normals into the body. Twist x = [v; w] at the origin (d = 6).
dimension: 3
tangent_planes: 2
contacts:
- {point: [-0.5, -0.5, -0.5], normal: [0, 0, 1]}
- {point: [-0.5, 0.5, -0.5], normal: [0, 0, 1]}
- {point: [0.5, -0.5, -0.5], normal: [0, 0, 1]}
- {point: [0.5, 0.5, -0.5], normal: [0, 0, 1]}

# The Lift and Flip problem of thesis section 5.6.5, in the vertical plane: flip a narrow
# unit-mass rectangle over by 180 degrees in place with two point fingers on its long edges.
#
# From the thesis: unit mass; friction finger/object 0.5, ground/object 1.0; at most 4.5 N of
# normal force per finger; contacts anywhere collision-free on the long edges; the fingers move
# only while the rectangle is statically stable. 2 x 4.5 N = 9 N < m g = 9.81 N, so the ground
# always carries part of the weight.
# Omitted by the thesis, stated here: the rectangle is 1.0 x 0.5 (the public code's, KINO
# tests/test_kinorrt.py, which uses f_max 6 and friction 0.8/0.3 instead); g = 9.81; the
# ground is the wall [2, -0.5, 20, 1] (its top at y = 0); start (2, 0.25, 0), goal
# (2, 0.25, pi) within 0.2 and 0.1 rad (the flipped pose; angles are compared modulo 2 pi);
# samples in x in [0.5, 3.5], y in [0.2, 0.8]. A finger is a point and may touch the ground
# (signed distance >= -0.01), which is how the fingers get under the rectangle to lift it.
name: lift-and-flip
kind: vertical
size: [1.0, 0.5]
mass: 1.0
gravity: 9.81
finger_friction: 0.5
environment_friction: 1.0
force_max: 4.5
fingers: 2
finger_sides: [bottom, top]      # the long edges
walls:
- [2.0, -0.5, 20.0, 1.0, 0.0]    # the ground
start: [2.0, 0.25, 0.0]
goal: [2.0, 0.25, 3.141592653589793]
goal_tolerance: [0.2, 0.1]
bounds: [0.5, 3.5, 0.2, 0.8]
seed: 0
time_limit: 60.0
rrt:
  goal_bias: 0.7        # ours, tuned on seeds 0, 1, 3, 5 (0.5: mean 23 s, 0.7 with w 2: 9 s)
  step: 0.2
  max_distance: 2.0
  angle_weight: 2.0     # ours: the flip is mostly rotation
  hand_samples: 3
  keep_fingers: 0.8
  primitives_per_hand: 2
  max_angle_step: 0.1
  penetration: 0.01

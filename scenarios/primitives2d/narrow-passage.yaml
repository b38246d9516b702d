# The Narrow Passage problem of thesis section 5.6.4: a single pusher pushes a 3.5 x 2
# rectangle through a hallway 3 wide (the planar peg-in-hole).
#
# From the thesis: object 3.5 x 2; hallway width 3; friction finger/object 0.8, wall/object
# 0.3; A = diag(1, 1, 0.2); one pusher.
# Omitted by the thesis, stated here: the layout. Two 5 x 7 blocks (the block size of the
# public code's layout, DMP2D test_kinorrt.py, whose hallway is 2.5) at x = -4 and 4, y = 5.5,
# leaving a hallway x in [-1.5, 1.5], y in [2, 9]. The object starts below it lying across
# (angle 0, so 3.5 > 3 must be turned by pi/2 to enter) at (0, 0) and must reach (0, 11) above
# it at angle pi/2 within 0.2 and 0.1 rad. No outer walls; samples are drawn in the box
# x in [-6.5, 6.5], y in [-2.5, 12.5].
name: narrow-passage
kind: top-down
size: [3.5, 2.0]
limit_surface: [1.0, 1.0, 0.2]
finger_friction: 0.8
environment_friction: 0.3
fingers: 1
finger_sides: [bottom, right, top, left]
walls:
- [-4.0, 5.5, 5.0, 7.0, 0.0]
- [4.0, 5.5, 5.0, 7.0, 0.0]
start: [0.0, 0.0, 0.0]
goal: [0.0, 11.0, 1.5707963267948966]
goal_tolerance: [0.2, 0.1]
bounds: [-6.5, 6.5, -2.5, 12.5]
seed: 0
time_limit: 60.0
rrt:
  goal_bias: 0.5
  step: 0.2
  max_distance: 2.0
  angle_weight: 1.0     # ours: the goal angle counts as much as position
  hand_samples: 3
  keep_fingers: 0.8
  primitives_per_hand: 2
  max_angle_step: 0.1
  penetration: 0.01

# The Maze problem of thesis section 5.6.3: push a block through a random 3 x 3 maze with a
# single point pusher. `primitives plan2d maze --seed N` plans maze N.
#
# From the thesis: one pusher; friction finger/object 0.8, wall/object 0.3; limit surface
# A = diag(1, 1, 0.2); random 3 x 3 mazes.
# Omitted by the thesis, stated here (facts of the authors' public 2D code, DMP2D
# tests/wilson.py and test_kinorrt.py, not its code): cell centres 4.25 (i, j); 24 candidate
# walls, boundary included; Wilson's loop-erased random walk from cell (0, 0) removes 8;
# walls 5.5 x 1.25, corridors 3.0 wide. The block is 1 x 1 (our choice), starts at the centre of
# cell (0, 0) at angle 0 and must reach the centre of the cell farthest from it along the maze
# (first in row order on ties) within 0.2, at any angle. The maze is drawn with numpy's
# default_rng(seed); the same seed seeds the RRT.
name: maze
kind: top-down
size: [1.0, 1.0]
limit_surface: [1.0, 1.0, 0.2]
finger_friction: 0.8
environment_friction: 0.3
fingers: 1
finger_sides: [bottom, right, top, left]
maze: [3, 3]
goal_tolerance: [0.2, 3.141592653589793]   # any angle
seed: 0
time_limit: 120.0
rrt:
  goal_bias: 0.5        # ours (DMP2D extends toward the goal 3/4 of the time)
  step: 0.2             # DMP2D rrt_kinodynamic.py L702
  max_distance: 2.0     # ours: 10 steps
  angle_weight: 0.1     # ours: the goal angle is free
  hand_samples: 3       # ours ("several locations", thesis L1704)
  keep_fingers: 0.8     # DMP2D: resample with p = 1/5
  primitives_per_hand: 2
  max_angle_step: 0.1
  penetration: 0.01

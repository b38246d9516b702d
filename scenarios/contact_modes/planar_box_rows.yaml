# Raw rows: a planar box (x = [vx, vy, w], d = 3) on the ground with its two bottom corners
# (-0.5, -0.5) and (0.5, -0.5): N_i = [n, p x n], T_i = [t, p x t] with t = (-n_y, n_x).
normal_rows:
- [0, 1, -0.5]
- [0, 1, 0.5]
tangent_rows:
- [[-1, 0, -0.5]]
- [[-1, 0, -0.5]]

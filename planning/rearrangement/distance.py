"""Distance functions of the rearrangement planner (thesis section 3.5).

A pose is (x, y, theta). The weighted norm of a pose difference d with weights w is
||d||_w = sqrt(sum_j (w_j d_j)^2): a weight scales a coordinate, so an angle weight is a length
(Word-IcRa's 31.75 mm per radian is 1.25 block sides). The angular difference of an object
with m radial symmetries is taken modulo 2 pi / m into [-pi/m, pi/m): the thesis wraps both
angles into [0, 2 pi / m) (3.5.1); taking the shortest difference after that wrap also makes a
square at 89.9 degrees as close to 0 as one at 0.1 degrees.
"""

import numpy as np
from scipy.optimize import linear_sum_assignment


def wrap_symmetric(angle: np.ndarray, symmetry: np.ndarray | int) -> np.ndarray:
    """`angle` modulo 2 pi / `symmetry`, into [-pi/m, pi/m) (thesis 3.5.1)."""
    period = 2.0 * np.pi / np.asarray(symmetry, dtype=float)
    return np.mod(np.asarray(angle, dtype=float) + period / 2.0, period) - period / 2.0


def pose_difference(poses: np.ndarray, goals: np.ndarray, symmetry: np.ndarray | int
                    ) -> np.ndarray:
    """poses - goals (broadcast, last axis x, y, theta), the angle wrapped by `symmetry`."""
    d = np.asarray(poses, dtype=float) - np.asarray(goals, dtype=float)
    d[..., 2] = wrap_symmetric(d[..., 2], symmetry)
    return d


def weighted_distances(poses: np.ndarray, goals: np.ndarray, weights: np.ndarray,
                       symmetry: np.ndarray | int) -> np.ndarray:
    """||p_i - g_i||_{w} for each object i (the terms of eq. 3.2); broadcasts over leading axes."""
    d = pose_difference(poses, goals, symmetry) * np.asarray(weights, dtype=float)
    return np.sqrt(np.einsum("...j,...j->...", d, d))


def weighted_euclidean(poses: np.ndarray, goals: np.ndarray, weights: np.ndarray,
                       symmetry: np.ndarray | int) -> float:
    """Eq. 3.2: sum_i ||p_i - g_i||_{w_i}."""
    return float(np.sum(weighted_distances(poses, goals, weights, symmetry)))


def assignment_cost_matrix(poses: np.ndarray, goals: np.ndarray, weights: np.ndarray,
                           symmetry: np.ndarray | int) -> np.ndarray:
    """C[i, j] = ||p_i - g_j||_w for n identical objects and n goals (thesis 3.5.2)."""
    poses = np.asarray(poses, dtype=float)
    goals = np.asarray(goals, dtype=float)
    return weighted_distances(poses[:, None, :], goals[None, :, :], weights, symmetry)


def linear_assignment(poses: np.ndarray, goals: np.ndarray, weights: np.ndarray,
                      symmetry: np.ndarray | int) -> tuple[np.ndarray, np.ndarray]:
    """The bijection A minimising eq. 3.3, by the Jonker-Volgenant algorithm of
    `scipy.optimize.linear_sum_assignment`: (A, distances) where object i goes to goal A[i]
    at distance distances[i]."""
    cost = assignment_cost_matrix(poses, goals, weights, symmetry)
    rows, cols = linear_sum_assignment(cost)
    assigned = np.empty(len(rows), dtype=int)
    assigned[rows] = cols
    return assigned, cost[rows, cols][np.argsort(rows)]


def assignment_distance(poses: np.ndarray, goals: np.ndarray, weights: np.ndarray,
                        symmetry: np.ndarray | int) -> float:
    """Eq. 3.3 for one set of identical objects: min over bijections A of sum_i C[i, A(i)]."""
    return float(np.sum(linear_assignment(poses, goals, weights, symmetry)[1]))

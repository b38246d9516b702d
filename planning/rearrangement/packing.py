"""Initial states: seeded random packings and packed grids of blocks (thesis 3.6.1)."""

import numpy as np

from planning.rearrangement.shapes import overlaps

CANDIDATES = 256
"""Random candidate poses tried at once for each block."""
MAX_ROUNDS = 200
"""Candidate batches tried for one block before the packing restarts."""
MAX_RESTARTS = 20
"""Restarts before a packing is declared infeasible."""
MAX_PACKING_FACTOR = 0.45
"""The densest random packing a problem may ask for: sequential random placement of squares
jams near 0.55 and takes seconds from about 0.5 (40 squares of 4 in 36 x 36: 6 s; 44: fails
after 150 s); the thesis' densest, Singulate, is 0.41. `validate_problem` checks it before
any sampling."""


def packing_factor(sizes: np.ndarray, region: np.ndarray) -> float:
    """Total block area over the area of `region` (width, height): the thesis' packing factor
    (e.g. 33 blocks of 4 x 4 in the 36 x 36 in-bounds area: 0.41)."""
    sizes = np.asarray(sizes, dtype=float)
    return float(np.sum(sizes[:, 0] * sizes[:, 1]) / np.prod(region))


def random_packing(sizes: np.ndarray, center: np.ndarray, region: np.ndarray,
                   rng: np.random.Generator, random_orientation: bool = True) -> np.ndarray:
    """Non-overlapping poses (n x 3) of blocks with `sizes` (n x 2) placed one after another
    uniformly at random so that they lie inside the rectangle `region` (width, height) around
    `center`; largest blocks first. Raises ValueError if no packing is found."""
    sizes = np.asarray(sizes, dtype=float)
    for _ in range(MAX_RESTARTS):
        poses = _try_packing(sizes, np.asarray(center, float), np.asarray(region, float), rng,
                             random_orientation)
        if poses is not None:
            return poses
    raise ValueError(f"could not pack {len(sizes)} blocks in a {region} region "
                     f"(packing factor {packing_factor(sizes, region):.2f})")


def _try_packing(sizes: np.ndarray, center: np.ndarray, region: np.ndarray,
                 rng: np.random.Generator, random_orientation: bool) -> np.ndarray | None:
    poses = np.zeros((len(sizes), 3))
    order = np.argsort(-sizes[:, 0] * sizes[:, 1], kind="stable")
    for count, i in enumerate(order):
        placed = order[:count]
        pose = _place_one(sizes[i], poses[placed], sizes[placed], center, region, rng,
                          random_orientation)
        if pose is None:
            return None
        poses[i] = pose
    return poses


def _place_one(size: np.ndarray, poses: np.ndarray, sizes: np.ndarray, center: np.ndarray,
               region: np.ndarray, rng: np.random.Generator, random_orientation: bool
               ) -> np.ndarray | None:
    for _ in range(MAX_ROUNDS):
        theta = rng.uniform(0, np.pi / 2, CANDIDATES) if random_orientation else np.zeros(
            CANDIDATES)
        c, s = np.abs(np.cos(theta)), np.abs(np.sin(theta))
        half = np.stack([c * size[0] + s * size[1], s * size[0] + c * size[1]], -1) / 2
        xy = center + rng.uniform(-0.5, 0.5, (CANDIDATES, 2)) * (region - 2 * half)
        inside = np.all(np.abs(xy - center) <= region / 2 - half, axis=1)
        for k in np.flatnonzero(inside):  # the candidates in the region, in order
            pose = np.array([xy[k, 0], xy[k, 1], theta[k]])
            if not np.any(overlaps(pose, size, poses, sizes)):
                return pose
    return None


def grid_packing(count: int, columns: int, pitch: float, center: np.ndarray,
                 rng: np.random.Generator) -> np.ndarray:
    """Poses (count x 3) of axis-aligned blocks in a grid of `columns` columns with spacing
    `pitch` centred on `center`, in a random order of the cells (classes are mixed)."""
    rows = -(-count // columns)
    ij = np.array([(i, j) for j in range(rows) for i in range(columns)][:count], dtype=float)
    xy = (ij - (np.array([columns, rows]) - 1) / 2.0) * pitch + np.asarray(center, float)
    xy = xy[rng.permutation(count)]
    return np.column_stack([xy, np.zeros(count)])

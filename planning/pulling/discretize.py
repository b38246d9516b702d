"""Discretisation of a support region into equal-area support points.

Protocol of the thesis' published code (read, not copied; see the project's facts file): lattice
points at integer multiples of the step that lie inside the region, plus ceil(perimeter / step)
points evenly spaced by arc length on the boundary. Every point carries the same area weight.
"""

from __future__ import annotations

import math

import numpy as np

from planning.pulling.regions import Region


def lattice_points(region: Region, step: float) -> np.ndarray:
    """Points (i * step, j * step) of the region's frame lying inside the region."""
    if step <= 0:
        raise ValueError("step must be positive")
    lo, hi = region.bounding_box()
    xs = np.arange(math.ceil(lo[0] / step), math.floor(hi[0] / step) + 1) * step
    ys = np.arange(math.ceil(lo[1] / step), math.floor(hi[1] / step) + 1) * step
    grid = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)
    if len(grid) == 0:
        return grid
    return grid[region.contains(grid)]


def discretize(region: Region, step: float) -> np.ndarray:
    """Lattice points plus evenly spaced boundary points, an (n, 2) array (section 2.5.2's R)."""
    return np.vstack([lattice_points(region, step), region.boundary_samples(step)])

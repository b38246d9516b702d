"""Shared helpers of the pulling tests."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from planning.pulling.moments import zero_moment_omega


def _vertex_omegas(points: np.ndarray, cop: np.ndarray) -> list[float]:
    """Rotations of every vertex of {p >= 0, sum p = 1, sum p x = cop} (supports of <= 3 points).

    The extremes of the exact class are attained at vertices, so min/max of this list are the
    exact bounds (independent brute force; no indeterminate points).
    """
    out = []
    n = len(points)
    for size in (1, 2, 3):
        for idx in itertools.combinations(range(n), size):
            a = np.vstack([np.ones(size), points[list(idx)].T])
            w, *_ = np.linalg.lstsq(a, np.array([1.0, cop[0], cop[1]]), rcond=None)
            if np.abs(a @ w - [1.0, cop[0], cop[1]]).max() > 1e-12 or w.min() < -1e-12:
                continue
            p = np.zeros(n)
            p[list(idx)] = np.clip(w, 0.0, None)
            out.append(zero_moment_omega(points, p))
    return out


@pytest.fixture(scope="session")
def vertex_omegas():
    """The brute-force vertex enumeration, as a fixture."""
    return _vertex_omegas

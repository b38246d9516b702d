"""The random n-pods of section 2.6.1 (the authors' final sampler): stated properties."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planning.pulling.discretize import lattice_points
from planning.pulling.npods import (
    AREA_MEAN,
    AREA_SPREAD,
    MAX_SEMI_AXIS,
    POD_RADIUS,
    Sector,
    _band_area,
    random_npod,
)
from planning.pulling.regions import Union

PODS = {feet: [random_npod(feet, np.random.default_rng(seed)) for seed in range(8)]
        for feet in (2, 3, 4)}


def _in_sector(points: np.ndarray, lo: float, hi: float, radius: float) -> np.ndarray:
    """Independent membership test: radius and polar angle (with a 1e-9 margin)."""
    ang = np.arctan2(points[:, 1], points[:, 0]) % (2.0 * math.pi)
    near_origin = np.linalg.norm(points, axis=1) < 1e-9
    inside_angle = (ang >= lo - 1e-9) & (ang <= hi + 1e-9)
    if hi >= 2.0 * math.pi - 1e-12:
        inside_angle |= ang <= 1e-9
    return (np.linalg.norm(points, axis=1) <= radius + 1e-9) & (inside_angle | near_origin)


@pytest.mark.parametrize("feet", [2, 3, 4])
def test_feet_areas_axes_and_sectors(feet):
    band = (AREA_MEAN - AREA_SPREAD, AREA_MEAN + AREA_SPREAD)
    for pod, _ in PODS[feet]:
        assert isinstance(pod, Union) and len(pod.parts) == feet
        for k, foot in enumerate(pod.parts):
            share = foot.area / (math.pi * POD_RADIUS**2)
            assert band[0] - 1e-12 <= share <= band[1] + 1e-12
            assert max(foot.a, foot.b) <= MAX_SEMI_AXIS + 1e-12
            lo, hi = k * 2 * math.pi / feet, (k + 1) * 2 * math.pi / feet
            u = np.array([math.cos(foot.angle), math.sin(foot.angle)])
            v = np.array([-u[1], u[0]])
            tips = foot.center + np.array([foot.a * u, -foot.a * u, foot.b * v, -foot.b * v])
            # the centre and the four axis tips lie in the foot's own sector
            assert _in_sector(np.vstack([foot.center, tips]), lo, hi, POD_RADIUS).all()


@pytest.mark.parametrize("feet", [2, 3, 4])
def test_contact_and_centre_of_mass(feet):
    for pod, contact in PODS[feet]:
        assert contact == pytest.approx(pod.parts[0].center, abs=0.0)
        weights = np.array([f.a * f.b for f in pod.parts])
        centres = np.array([f.center for f in pod.parts])
        stated = weights @ centres / weights.sum()  # area-weighted mean of the foot centres
        assert pod.centroid == pytest.approx(stated, abs=1e-12)
        lattice = lattice_points(pod, 0.0005)  # brute force: mean of a fine lattice
        assert np.linalg.norm(lattice.mean(axis=0) - stated) < 5e-4
        ring = [f.boundary_points(128) for f in pod.parts]  # feet are disjoint
        for i, f in enumerate(pod.parts):
            assert not any(f.contains(ring[j]).any() for j in range(feet) if j != i)


def test_same_seed_same_pod_other_seed_other_pod():
    a, ca = random_npod(3, np.random.default_rng(11))
    b, cb = random_npod(3, np.random.default_rng(11))
    c, _ = random_npod(3, np.random.default_rng(12))
    assert np.array_equal(ca, cb)
    assert all(np.array_equal(f.center, g.center) and (f.a, f.b, f.angle) == (g.a, g.b, g.angle)
               for f, g in zip(a.parts, b.parts, strict=True))
    assert not np.array_equal(a.parts[0].center, c.parts[0].center)


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 6), st.floats(0.02, 0.98), st.floats(0.02, 0.98), st.floats(0.0, 6.28))
def test_sector_exit_distance_matches_marching(feet, rf, tf, heading):
    sector = Sector(0.0, 2 * math.pi / feet, 0.1)
    t = tf * sector.hi
    p = 0.1 * rf * np.array([math.cos(t), math.sin(t)])
    d = np.array([math.cos(heading), math.sin(heading)])
    s = np.linspace(0.0, 0.25, 50001)
    inside = _in_sector(p + s[:, None] * d, sector.lo, sector.hi, 0.1)
    marched = s[np.argmin(inside)] if not inside.all() else s[-1]
    assert sector.exit_distance(p, d) == pytest.approx(marched, abs=1e-5)


@pytest.mark.parametrize("b_max", [0.01, 0.02, 0.03])
def test_band_area_matches_quadrature(b_max):
    f_l, f_u = 0.0075 * math.pi * 0.1249**2, 0.0125 * math.pi * 0.1249**2
    a_max = 0.03
    a_min = f_l / (math.pi * b_max)
    a = np.linspace(a_min, a_max, 200001)
    height = np.minimum(b_max, f_u / (math.pi * a)) - f_l / (math.pi * a)
    assert _band_area(a_min, a_max, b_max, f_l, f_u) == pytest.approx(
        np.trapezoid(height, a), rel=1e-6)

"""Unit moments (2.12), their monotonicity and rotation centres of given pressures."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate, optimize

from planning.pulling.discretize import lattice_points
from planning.pulling.moments import (
    moment_surface,
    rotation_centre,
    unit_moment_derivatives,
    unit_moments,
    zero_moment_omega,
)
from planning.pulling.regions import disk

coords = st.floats(-0.2, 0.2, allow_nan=False).filter(lambda v: abs(v) > 1e-3)


def test_unit_moment_is_minus_cross_product():
    rng = np.random.default_rng(0)
    pts = rng.uniform(-0.1, 0.1, (50, 2))
    omega = -7.3
    v = np.column_stack([-omega * pts[:, 1], 1.0 + omega * pts[:, 0]])  # A(x) [0, 1, w] (2.1)
    expected = -(pts[:, 0] * v[:, 1] - pts[:, 1] * v[:, 0]) / np.linalg.norm(v, axis=1)
    assert np.allclose(unit_moments(pts, omega), expected)
    assert np.allclose(moment_surface(pts, omega)[:, 2], expected)


@given(x=coords, y=coords, w=st.floats(-50, 50))
def test_moment_non_increasing_with_derivative(x, y, w):
    p = np.array([[x, y]])
    h = 1e-6
    numeric = (unit_moments(p, w + h) - unit_moments(p, w - h)) / (2 * h)
    analytic = unit_moment_derivatives(p, w)
    assert analytic[0] <= 0.0
    assert numeric[0] == pytest.approx(analytic[0], rel=1e-4, abs=1e-6)


@given(x=coords, y=coords)
def test_single_point_rotates_about_bisector_point(x, y):
    # zero moment <=> the friction line passes through the contact: x . (x - rc) = 0
    xr, omega = rotation_centre(np.array([[x, y]]), np.array([1.0]))
    assert xr == pytest.approx((x * x + y * y) / x, rel=1e-9)
    assert omega == pytest.approx(-x / (x * x + y * y), rel=1e-9)


def test_symmetric_pair_closed_form():
    pts = np.array([[0.05, 0.03], [0.05, -0.03]])
    xr, _ = rotation_centre(pts, np.array([0.5, 0.5]))
    assert xr == pytest.approx((0.05**2 + 0.03**2) / 0.05, rel=1e-10)


def test_translation_when_cop_on_pull_line():
    pts = np.array([[0.05, -0.1], [-0.05, -0.1]])
    xr, omega = rotation_centre(pts, np.array([0.5, 0.5]))
    assert omega == 0.0 and math.isinf(xr)


def _continuum_disk_moment(centre, radius, omega):
    def f(r, t):
        x, y = centre[0] + r * math.cos(t), centre[1] + r * math.sin(t)
        return float(unit_moments(np.array([[x, y]]), omega)[0]) * r

    val, _ = integrate.dblquad(f, 0, 2 * math.pi, 0, radius, epsabs=1e-10, epsrel=1e-8)
    return val


def test_uniform_disk_rotation_centre_matches_quadrature():
    # independent oracle: the continuum disk's zero-moment omega by 2D quadrature and brentq
    centre, radius = np.array([0.03, -0.05]), 0.04
    ref = optimize.brentq(lambda w: _continuum_disk_moment(centre, radius, w), -200.0, -1e-3,
                          xtol=1e-10)
    pts = lattice_points(disk(centre, radius), 0.0005)  # uniform pressure, ~20000 cells
    omega = zero_moment_omega(pts, np.full(len(pts), 1.0 / len(pts)))
    assert omega == pytest.approx(ref, rel=1e-3)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_zero_moment_root(seed):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-0.1, 0.1, (12, 2))
    p = rng.dirichlet(np.ones(12))
    omega = zero_moment_omega(pts, p)
    if omega != 0.0:
        assert abs(unit_moments(pts, omega) @ p) < 1e-10


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), start=st.sampled_from(["root", "near", "far"]))
def test_zero_moment_root_from_any_start(seed, start):
    """Started at the root itself (the warm start of the bound search), near it or far away, on
    dense supports with kinks (a point close to the rotation centre)."""
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-0.1, 0.1, (300, 2))
    p = rng.dirichlet(np.full(300, 0.3))
    ref = zero_moment_omega(pts, p)
    if ref == 0.0:
        return
    omega0 = {"root": ref, "near": ref * (1 + 1e-6), "far": ref * 20.0}[start]
    omega = zero_moment_omega(pts, p, omega0)
    assert abs(unit_moments(pts, omega) @ p) < 1e-10
    assert omega == pytest.approx(ref, rel=1e-9)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 100_000))
def test_zero_moment_root_is_a_sign_change_on_a_lattice(seed):
    """Support points on the pull-line's normal (y = 0) make the moment jump where the rotation
    centre passes one; the answer must still be where the moment changes sign (the case where
    the slope is huge, a point a hair off the axis, is `test_mit_rect1_...` in test_bounds)."""
    rng = np.random.default_rng(seed)
    g = np.arange(-10, 11) * 0.004
    pts = np.array([(x, y) for x in g for y in g[10:]])  # y >= 0, a row on y = 0
    p = np.zeros(len(pts))
    idx = rng.choice(len(pts), int(rng.integers(2, 40)), replace=False)
    p[idx] = rng.dirichlet(np.full(len(idx), 0.5))
    omega = zero_moment_omega(pts, p)
    if omega == 0.0:
        return
    eps = 1e-9 * max(1.0, abs(omega))
    before, after = unit_moments(pts, omega - eps) @ p, unit_moments(pts, omega + eps) @ p
    assert before >= -1e-12 and after <= 1e-12

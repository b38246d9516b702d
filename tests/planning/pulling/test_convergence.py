"""Distance to convergence, orientation-bound integration (2.17-2.21) and Fourier fits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planning.pulling.convergence import (
    deviation_grid,
    distance_to_convergence,
    integrate_orientation_bounds,
)
from planning.pulling.fourier import fit_fourier


def test_linear_rate_closed_form():
    grid = deviation_grid(201)
    k = 7.0
    s = distance_to_convergence(grid, -k * grid)
    assert s == pytest.approx(math.log(90.0) / k, rel=1e-12)


def test_sine_rate_against_closed_form():
    # d rho / ds = -k sin(rho): tan(rho/2) = tan(rho0/2) exp(-k s)
    grid = np.linspace(-math.pi, math.pi, 20001)
    k = 5.0
    s = distance_to_convergence(grid, -k * np.sin(grid))
    exact = math.log(math.tan(math.pi / 4) / math.tan(math.radians(0.5))) / k
    assert s == pytest.approx(exact, rel=1e-6)


def test_stalling_rate_never_converges():
    grid = deviation_grid(201)
    assert math.isinf(distance_to_convergence(grid, np.where(grid > 0.5, 0.0, -grid)))


def test_orientation_bounds_bracket_any_rate_between():
    # Proposition 2.6: with alpha >= omega >= beta the orientation stays between u and l
    def upper(r):
        return max(-2.0 * math.sin(r), -6.0 * math.sin(r))

    def lower(r):
        return min(-2.0 * math.sin(r), -6.0 * math.sin(r))

    def true(r):
        return -4.0 * math.sin(r)

    headings = np.array([0.0, 0.5, -0.3, 1.0])
    lengths = np.array([0.1, 0.2, 0.15, 0.3])
    theta0 = 0.5 - math.pi + 1.2
    bounds = integrate_orientation_bounds(upper, lower, theta0, headings, lengths)
    truth = integrate_orientation_bounds(true, true, theta0, headings, lengths)[:, 0]
    assert np.all(bounds[:, 1] - 1e-9 <= truth) and np.all(truth <= bounds[:, 0] + 1e-9)
    straight = integrate_orientation_bounds(true, true, 1.0 - math.pi, np.zeros(1), np.ones(1), 200)
    rho = straight[-1, 0] + math.pi
    assert math.tan(rho / 2) == pytest.approx(math.tan(0.5) * math.exp(-4.0), rel=1e-6)


def test_fourier_fit_recovers_a_trig_polynomial():
    grid = deviation_grid(201)
    f = 0.3 - 2.0 * np.sin(grid) + 0.5 * np.cos(3 * grid) + 0.1 * np.sin(4 * grid)
    fit = fit_fourier(grid, f, order=6)
    assert fit.a0 == pytest.approx(0.3) and fit.b[0] == pytest.approx(-2.0)
    assert fit.a[2] == pytest.approx(0.5) and fit.b[3] == pytest.approx(0.1)
    x = 0.37
    h = 1e-6
    assert fit.derivative(x) == pytest.approx((fit(x + h) - fit(x - h)) / (2 * h), rel=1e-6)
    with pytest.raises(ValueError):
        fit_fourier(grid[:5], f[:5], order=6)

"""Integrated orientation bounds (thesis 2.17-2.21, Proposition 2.6) and distance to convergence.

The deviation rho is the angle from the stable pulling configuration (centre of pressure straight
behind the contact) to the centre of pressure, counter-clockwise; d rho / ds = omega(rho) when the
contact is pulled a distance s along a straight line (Theorem 2.2: omega < 0 for rho in (0, pi)).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

BoundFn = Callable[[float], float]


def deviation_grid(count: int = 201) -> np.ndarray:
    """The authors' sweep: linspace(-pi, pi, 201)."""
    return np.linspace(-math.pi, math.pi, count)


def wrap_angle(a: float) -> float:
    """Angle in [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _segment_distance(r0: float, r1: float, w0: float, w1: float, lo: float, hi: float) -> float:
    """Exact integral of d rho / |w(rho)| over [lo, hi] for w linear between (r0,w0), (r1,w1)."""
    slope = (w1 - w0) / (r1 - r0)
    wa, wb = w0 + slope * (lo - r0), w0 + slope * (hi - r0)
    if wa * wb <= 0.0:
        return math.inf
    if abs(wb - wa) <= 1e-12 * abs(wa):
        return (hi - lo) / abs(wa)
    return abs(math.log(wb / wa) / slope)


def distance_to_convergence(
    angles: np.ndarray, rates: np.ndarray, start: float = math.pi / 2, stop: float = math.radians(1)
) -> float:
    """Distance pulled until d rho / ds = rate(rho), from rho = start, reaches |rho| = stop.

    `rates` sampled at `angles` (ascending), linearly interpolated and integrated exactly on each
    piece (section 2.6.1). start > stop > 0 (the rates there are negative); inf if it stalls.
    """
    a, w = np.asarray(angles, float), np.asarray(rates, float)
    if not (0.0 < stop < start <= a[-1]) or start < a[0]:
        raise ValueError("need 0 < stop < start inside the sampled angles")
    knots = np.unique(np.concatenate([[stop, start], a[(a > stop) & (a < start)]]))
    vals = np.interp(knots, a, w)
    total = 0.0
    for k in range(len(knots) - 1):
        if vals[k] >= 0.0 or vals[k + 1] >= 0.0:
            return math.inf
        total += _segment_distance(knots[k], knots[k + 1], vals[k], vals[k + 1],
                                   knots[k], knots[k + 1])
    return total


def integrate_orientation_bounds(
    upper: BoundFn, lower: BoundFn, theta0: float, headings: np.ndarray,
    lengths: np.ndarray, substeps: int = 20,
) -> np.ndarray:
    """Orientation bounds u, l along a polyline pull (2.17-2.21, Proposition 2.6).

    theta0: the known initial orientation (u = l = theta0, world frame, the stable configuration
    at heading phi is theta = phi - pi); headings phi_i and lengths d_i of the segments; upper /
    lower: the angular-velocity bounds alpha, beta of the deviation. Returns (k+1, 2) rows [u, l]
    at the segment ends, integrated with RK4 (`substeps` per segment).
    """
    out = np.empty((len(headings) + 1, 2))
    u = lo = theta0
    out[0] = u, lo
    for i, (phi, d) in enumerate(zip(headings, lengths, strict=True)):
        h = float(d) / substeps
        for _ in range(substeps):
            u = _rk4(upper, u, phi, h)
            lo = _rk4(lower, lo, phi, h)
        out[i + 1] = u, lo
    return out


def _rk4(rate: BoundFn, theta: float, phi: float, h: float) -> float:
    def f(t: float) -> float:
        return rate(wrap_angle(t - phi + math.pi))

    k1 = f(theta)
    k2 = f(theta + 0.5 * h * k1)
    k3 = f(theta + 0.5 * h * k2)
    k4 = f(theta + h * k3)
    return theta + h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0

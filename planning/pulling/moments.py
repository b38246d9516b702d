"""Frictional moments at the contact point for the twist [0, 1, omega] (thesis 2.5-2.14).

Contact frame: contact point at the origin, pulled at unit speed along +y. With mu * f0 = 1 the
unit moment of a point x is g(x) = -x cross v(x) / |v(x)| (2.12) with v(x) = A(x) [0, 1, omega]
(2.1-2.2), which expands to g = -(x1 + omega |x|^2) / |v|. It is minus the omega-derivative of the
point's dissipation |v(x)| (2.7), so g is non-increasing in omega: dg/domega = -x2^2 / |v|^3.
A point exactly at the rotation centre has an indeterminate moment in [-|x|, |x|]; here it is 0.
"""

from __future__ import annotations

import math

import numpy as np


def _speed(x: np.ndarray, y: np.ndarray, omega: float) -> np.ndarray:
    return np.sqrt((omega * y) ** 2 + (1.0 + omega * x) ** 2)


def unit_moments(points: np.ndarray, omega: float) -> np.ndarray:
    """g(x) of equation (2.12) for every support point (mu * f0 = 1)."""
    p = np.asarray(points, dtype=float)
    x, y = p[:, 0], p[:, 1]
    s = _speed(x, y, omega)
    num = -(x + omega * (x * x + y * y))
    return np.divide(num, s, out=np.zeros_like(num), where=s > 0)


def unit_moment_derivatives(points: np.ndarray, omega: float) -> np.ndarray:
    """dg/domega = -x2^2 / |v|^3 (derivative of (2.12))."""
    p = np.asarray(points, dtype=float)
    s = _speed(p[:, 0], p[:, 1], omega)
    num = -(p[:, 1] ** 2)
    return np.divide(num, s**3, out=np.zeros_like(num), where=s > 0)


def moment_surface(points: np.ndarray, omega: float) -> np.ndarray:
    """The normalised-moment surface G(R) of (2.13): rows [x, y, g(x)]."""
    p = np.asarray(points, dtype=float)
    return np.column_stack([p, unit_moments(p, omega)])


def frictional_moment(points: np.ndarray, pressure: np.ndarray, omega: float) -> float:
    """Total moment sum_i g(x_i) p_i of a discrete normalised pressure (2.6, 2.14)."""
    return float(unit_moments(points, omega) @ np.asarray(pressure, dtype=float))


def _moment_and_slope(points: np.ndarray, weights: np.ndarray, omega: float) -> tuple[float, float]:
    return (
        float(unit_moments(points, omega) @ weights),
        float(unit_moment_derivatives(points, omega) @ weights),
    )


def zero_moment_omega(
    points: np.ndarray, weights: np.ndarray, omega0: float = 0.0, tol: float = 1e-13
) -> float:
    """The omega where sum_i w_i g_i(omega) = 0 (the rotation of this pressure, [76]).

    The moment is non-increasing in omega, equals -x0 at omega = 0 (x0 = the centre of pressure's
    x in the contact frame) and tends to sum w |x| > 0 as omega -> -inf (x0 > 0; mirrored for
    x0 < 0). Safeguarded Newton inside a bracket grown by doubling from omega0: a step that leaves
    the bracket is replaced by the bracket's secant point, and three steps in a row that do not
    halve (Newton crawling past a support point's kink) by the bracket's middle.
    """
    w = np.asarray(weights, dtype=float)
    pts = np.asarray(points, dtype=float)
    keep = w > 0
    pts, w = pts[keep], w[keep]
    x0 = float(w @ pts[:, 0]) / float(w.sum())
    if x0 == 0.0:
        return 0.0
    side = -1.0 if x0 > 0 else 1.0  # sign of the root
    lo, hi = (-math.inf, 0.0) if side < 0 else (0.0, math.inf)
    m_lo, m_hi = (math.nan, -x0) if side < 0 else (-x0, math.nan)  # M(0) = -x0
    slow, step = 0, math.inf  # steps in a row that shrank by less than half (linear progress)
    omega = omega0 if side * omega0 > 0 else side / max(float(np.abs(pts).max()), 1e-12)
    for _ in range(200):
        m, dm = _moment_and_slope(pts, w, omega)
        if m == 0.0:
            return omega
        if m > 0:
            lo, m_lo = omega, m
        else:
            hi, m_hi = omega, m
        newton = omega - m / dm if dm < 0 else math.nan
        small = tol * max(1.0, abs(omega))
        if abs(newton - omega) <= small:
            # a step below the tolerance: the root if the moment changes sign within it (a
            # support point near the rotation centre makes |dm| huge far from the root)
            probe = omega + (small if m > 0 else -small)
            m_probe = float(unit_moments(pts, probe) @ w)
            if (m_probe <= 0) if m > 0 else (m_probe >= 0):
                return newton if min(omega, probe) <= newton <= max(omega, probe) else omega
            lo, m_lo, hi, m_hi = (probe, m_probe, hi, m_hi) if m > 0 else (lo, m_lo, probe, m_probe)
            newton = math.nan
        if math.isinf(lo) or math.isinf(hi):
            nxt = omega * 2.0
        elif slow >= 3:  # Newton crawling (a kink near a support point): halve the bracket
            nxt, slow = 0.5 * (lo + hi), 0
        elif lo < newton < hi:
            nxt = newton
        else:  # Newton overshot the bracket: its secant point if well inside, else the middle
            nxt = secant_or_middle(lo, m_lo, hi, m_hi, 0.01)
        if abs(nxt - omega) <= tol * max(1.0, abs(omega)):
            return nxt
        slow = slow + 1 if abs(nxt - omega) > 0.5 * step else 0
        step, omega = abs(nxt - omega), nxt
    return omega


def secant_or_middle(a: float, fa: float | None, b: float, fb: float | None,
                     margin: float) -> float:
    """Secant point of the bracket [a, b] of a decreasing function (fa > 0 > fb) if it falls
    more than `margin` of the bracket inside it, else the middle; None: a value not known."""
    if fa is not None and fb is not None and fa > fb:
        w = b - a
        c = a + fa * w / (fa - fb)
        if a + margin * w < c < b - margin * w:
            return c
    return 0.5 * (a + b)


def rotation_centre(points: np.ndarray, pressure: np.ndarray) -> tuple[float, float]:
    """Rotation centre [x_r, 0] and omega of a given pressure (zero moment about the contact).

    Returns (x_r, omega) with x_r = -1 / omega (2.3); x_r is inf when the centre of pressure lies
    on the pull line (pure translation, omega = 0).
    """
    omega = zero_moment_omega(points, pressure)
    return (math.inf if omega == 0.0 else -1.0 / omega), omega

"""Angular-velocity bounds: the fast solver against independent oracles (Algorithm 1 on Clp,
vertex enumeration, random pressures), closed forms, invariances and error cases."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from planning.pulling.bounds import PullingBoundSolver, angular_velocity_bounds
from planning.pulling.convergence import deviation_grid
from planning.pulling.discretize import discretize
from planning.pulling.literal_algorithm1 import (
    algorithm1_bounds,
    is_feasible_lp,
    moment_extreme_lp,
)
from planning.pulling.mit_pushing_dataset import contact_points, load_mit_objects
from planning.pulling.moments import zero_moment_omega
from planning.pulling.sweep import bound_sweep, contact_rotation


def _case(seed: int, n: int | None = None):
    rng = np.random.default_rng(seed)
    n = n or int(rng.integers(3, 14))
    pts = rng.uniform(-0.1, 0.1, (n, 2)) + rng.uniform(-0.05, 0.05, 2)
    w = rng.dirichlet(np.ones(n))
    return rng, pts, w, w @ pts


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 100_000))
def test_exact_bounds_equal_vertex_enumeration(vertex_omegas, seed):
    _, pts, _, cop = _case(seed, 7)
    lo, hi = angular_velocity_bounds(pts, cop, axis_segments=[])
    om = vertex_omegas(pts, cop)
    assert lo == pytest.approx(min(om), rel=1e-6, abs=1e-7)
    assert hi == pytest.approx(max(om), rel=1e-6, abs=1e-7)


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 100_000), capped=st.booleans())
def test_against_algorithm1_on_clp(seed, capped):
    rng, pts, w, cop = _case(seed)
    cap = max(1.5 / len(pts), float(w.max()) * 1.01) if capped else None
    fast = angular_velocity_bounds(pts, cop, cap, axis_segments=[])
    ref = algorithm1_bounds(pts, cop, cap, segments=[])
    # Clp's own feasibility tolerance (~1e-7 on the constraints) limits the reference
    assert fast == pytest.approx(ref, rel=2e-4, abs=1e-5)


def _margin(pts, cop, cap, segs, omega: float) -> float:
    """Clp: how feasible omega is, min(Mmax, -Mmin) (> 0 inside, < 0 outside)."""
    hi = moment_extreme_lp(pts, cop, omega, 1.0, cap, segs)
    lo = moment_extreme_lp(pts, cop, omega, -1.0, cap, segs)
    return min(hi, -lo)


def _is_end(pts, cop, cap, segs, end: float, outward: float) -> bool:
    """Clp: feasible just inside `end`, or `end` an interval that is a point (three points and
    no cap fix the pressure), and infeasible just beyond it (outward = +1 / -1)."""
    d = 1e-4 * max(1.0, abs(end))
    inside = (_margin(pts, cop, cap, segs, end - outward * d) > 0
              or abs(_margin(pts, cop, cap, segs, end)) < 1e-7)
    return inside and _margin(pts, cop, cap, segs, end + outward * d) < 0


# seed 53457: three points, feasible on [7.43, 7.76] and [10.45, 11.59] (a CI counterexample)
@example(seed=53457, capped=False)
@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 100_000), capped=st.booleans())
def test_indeterminate_points_give_the_hull_of_the_feasible_set(seed, capped):
    """With the extra points the feasible set may be several intervals: each bound is an end
    of one (Clp), and no rotation centre of the scan grid beyond it is feasible (Clp)."""
    rng, pts, w, cop = _case(seed)
    cap = max(1.5 / len(pts), float(w.max()) * 1.01) if capped else None
    segs, step = [(-0.2, 0.2)], 0.01
    lo, hi = angular_velocity_bounds(pts, cop, cap, axis_segments=segs, scan_step=step)
    assert _is_end(pts, cop, cap, segs, lo, -1.0) and _is_end(pts, cop, cap, segs, hi, 1.0)
    xr = np.append(np.arange(-0.2, 0.2, step), 0.2)
    omegas = -1.0 / xr[np.abs(xr) > 1e-9]
    for om in omegas[(omegas < lo - 1e-6) | (omegas > hi + 1e-6)]:
        assert _margin(pts, cop, cap, segs, float(om)) < 1e-9


def test_two_interval_case_against_a_dense_scan():
    """Brute force: the hull of Clp feasibility on a 2 mrad/m grid of omega."""
    _, pts, _, cop = _case(53457)
    segs = [(-1.0, 1.0)]
    grid = np.arange(7.0, 12.5, 0.002)
    ok = grid[[is_feasible_lp(pts, cop, float(om), None, segs) for om in grid]]
    assert np.any(np.diff(ok) > 1.0)  # two intervals
    lo, hi = angular_velocity_bounds(pts, cop, None, axis_segments=segs)
    assert lo == pytest.approx(ok.min(), abs=0.002) and hi == pytest.approx(ok.max(), abs=0.002)


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 100_000), capped=st.booleans())
def test_lp_values_match_clp_along_a_sweep(seed, capped):
    rng, pts, w, cop = _case(seed, 30)
    cap = 2.0 / len(pts) if capped and (w.max() < 2.0 / len(pts)) else None
    cap = cap if capped else None
    try:
        solver = PullingBoundSolver(pts, cop, cap)
    except ValueError:
        return
    solver._set_frame(0.0, [(-0.05, 0.05)])
    for omega in rng.uniform(-40, 40, 6):
        for sense in (1.0, -1.0):
            v, _ = solver._moment_extreme(float(omega), sense)
            ref = moment_extreme_lp(pts, cop, float(omega), sense, cap, [(-0.05, 0.05)])
            assert v == pytest.approx(ref, abs=2e-6)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 100_000), capped=st.booleans())
def test_random_pressures_with_the_cop_stay_inside(seed, capped):
    rng, pts, w, cop = _case(seed, 10)
    cap = float(w.max()) * 1.5 if capped else None
    lo, hi = angular_velocity_bounds(pts, cop, cap, axis_segments=[])
    null = np.linalg.svd(np.vstack([np.ones(len(pts)), pts.T]))[2][3:]
    seen = []
    for _ in range(200):
        d = rng.normal(size=len(null)) @ null
        steps = [s for s in (1e3, 3.0, 1.0, 0.3, 0.1, 0.03, 0.01)
                 if (w + s * d).min() >= 0 and (cap is None or (w + s * d).max() <= cap)]
        p = w + steps[0] * d if steps else w
        omega = zero_moment_omega(pts, p)
        assert lo - 1e-7 <= omega <= hi + 1e-7
        seen.append(omega)
    assert min(seen) >= lo - 1e-7 and max(seen) <= hi + 1e-7


def test_extremes_are_attained_by_lp_vertices():
    _, pts, _, cop = _case(3, 9)
    solver = PullingBoundSolver(pts, cop)
    lo, hi = solver.bounds(0.0, [])
    for target, sense in ((hi, 1.0), (lo, -1.0)):
        _, omega = solver._moment_extreme(target, sense)
        assert omega == pytest.approx(target, abs=1e-6)


def test_single_point_and_symmetric_cases():
    pt = np.array([[0.04, -0.03]])
    lo, hi = angular_velocity_bounds(pt, pt[0])
    assert lo == pytest.approx(-0.04 / 0.0025, abs=1e-7) and hi == pytest.approx(lo, abs=1e-7)
    pts = np.array([[0.05, -0.1], [-0.05, -0.1], [0.0, -0.2]])
    assert angular_velocity_bounds(pts, np.array([0.0, -0.12])) == (0.0, 0.0)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 100_000), capped=st.booleans())
def test_mirror_about_pull_axis_swaps_and_negates(seed, capped):
    _, pts, w, cop = _case(seed)
    cap = float(w.max()) * 1.2 if capped else None
    segs = [(0.01, 0.07)]
    lo, hi = angular_velocity_bounds(pts, cop, cap, axis_segments=segs)
    flip = np.array([-1.0, 1.0])
    mlo, mhi = angular_velocity_bounds(pts * flip, cop * flip, cap, axis_segments=[(-0.07, -0.01)])
    assert mlo == pytest.approx(-hi, abs=2e-7) and mhi == pytest.approx(-lo, abs=2e-7)


def test_rotation_sweep_equals_fresh_solves():
    _, pts, w, cop = _case(11, 40)
    solver = PullingBoundSolver(pts, cop, 2.0 / 40 if w.max() < 0.05 else None)
    hint = None
    for psi in np.linspace(0.0, 3.0, 7):
        got = solver.bounds(float(psi), [], hint=hint)
        hint = got
        rot = np.array([[np.cos(psi), -np.sin(psi)], [np.sin(psi), np.cos(psi)]])
        fresh = angular_velocity_bounds(pts @ rot.T, rot @ cop, solver.cap
                                        if np.isfinite(solver.cap) else None, axis_segments=[])
        assert got == pytest.approx(fresh, abs=2e-7)


def test_restricted_class_is_inside_exact_class():
    _, pts, w, cop = _case(5, 25)
    lo, hi = angular_velocity_bounds(pts, cop)
    clo, chi = angular_velocity_bounds(pts, cop, float(w.max()) * 1.1)
    assert lo - 1e-7 <= clo <= chi <= hi + 1e-7


def test_errors():
    pts = np.array([[0.0, -0.1], [0.1, -0.1], [0.0, -0.2]])
    with pytest.raises(ValueError, match="convex hull"):
        angular_velocity_bounds(pts, np.array([0.5, 0.5]))
    with pytest.raises(ValueError, match="cannot sum to 1"):
        angular_velocity_bounds(pts, pts.mean(axis=0), pressure_max=0.2)
    with pytest.raises(ValueError, match="reach"):
        angular_velocity_bounds(pts, np.array([0.09, -0.1]), pressure_max=0.4)
    with pytest.raises(ValueError):
        angular_velocity_bounds(np.zeros((0, 2)), np.zeros(2))
    with pytest.raises(ValueError):
        angular_velocity_bounds(pts, pts.mean(axis=0), pressure_max=-1.0)


def test_mit_rect1_sweep_ends_are_feasible_edges_on_clp():
    """Table 2.1's MIT rect1 (first contact, U = 2 / N): at deviation 22.5 degrees a support point
    sits on the axis at the rotation centre, where the moment's slope is huge; a root finder that
    stopped on its tiny Newton step there gave -16.67 rad/m, infeasible on Clp (the edge is
    -14.04). Every end of the sweep must be feasible just inside and infeasible just outside."""
    region = load_mit_objects()["rect1"]
    contact = contact_points(region, 10)[0]
    cop = (2.0 / 3.0) * region.centroid + (1.0 / 3.0) * contact
    pts = discretize(region, 0.004)
    cap = 2.0 / len(pts)
    grid = deviation_grid(201)
    devs = grid[(grid >= 0) & (grid <= np.pi / 2 + 1e-12)][:26]
    b = bound_sweep(region, pts, contact, cop, devs, cap)
    for k in (0, 12, 25):
        psi = contact_rotation(contact, cop, float(devs[k]))
        rot = np.array([[np.cos(psi), -np.sin(psi)], [np.sin(psi), np.cos(psi)]])
        p, c = (pts - contact) @ rot.T, rot @ (cop - contact)
        chords = region.translated(-contact).line_chords(np.array([np.cos(psi), -np.sin(psi)]))
        lo, hi = b[k]
        inside = [is_feasible_lp(p, c, w, cap, chords) for w in (lo + 1e-5, hi - 1e-5)]
        outside = [is_feasible_lp(p, c, w, cap, chords) for w in (lo - 1e-3, hi + 1e-3)]
        assert inside == [True, True] and outside == [False, False]

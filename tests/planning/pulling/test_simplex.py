"""The moment-LP simplex and its dual bound against an independent LP solver (scipy's HiGHS)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from planning.pulling.simplex import MomentSimplex


def _lp(seed: int, capped: bool):
    """Random support points, a centre of pressure they can carry, and a pressure cap."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(4, 40))
    pts = rng.uniform(-0.1, 0.1, (n, 2))
    w = rng.dirichlet(np.ones(n))
    cap = 1.5 * float(w.max()) if capped else np.inf
    return rng, pts, np.full(n, cap), w @ pts


def _highs_max(c, pts, ub, cop) -> float:
    """max c . p by HiGHS; -inf when no pressure of the class has this centre."""
    a_eq = np.vstack([np.ones(len(pts)), pts.T])
    bounds = [(0.0, None if np.isinf(u) else u) for u in ub]
    res = linprog(-c, A_eq=a_eq, b_eq=[1.0, *cop], bounds=bounds, method="highs")
    assert res.status in (0, 2)
    return -res.fun if res.status == 0 else -np.inf


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 100_000), capped=st.booleans())
def test_maximise_and_dual_bound_match_highs(seed, capped):
    rng, pts, ub, cop = _lp(seed, capped)
    lp = MomentSimplex(pts[:, 0], pts[:, 1], ub, cop)
    for _ in range(3):  # warm-started solves with new objectives
        c = rng.normal(size=len(pts))
        ref = _highs_max(c, pts, ub, cop)
        assert lp.maximise(c) == pytest.approx(ref, abs=1e-9)
        rows = (c[None], pts[None, :, 0], pts[None, :, 1], ub[None])
        # the optimal multipliers close the duality gap
        assert lp.upper_bounds(*rows[:1], lp.duals(), *rows[1:])[0] == pytest.approx(ref, abs=1e-9)
        # any multipliers bound from above (weak duality)
        pi = lp.duals() + rng.normal(scale=0.5, size=3)
        assert lp.upper_bounds(*rows[:1], pi, *rows[1:])[0] >= ref - 1e-12


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 100_000), capped=st.booleans())
def test_dual_bound_of_changed_columns_is_an_upper_bound(seed, capped):
    """Rows that move two columns and switch them on or off (the indeterminate points)."""
    rng, pts, ub, cop = _lp(seed, capped)
    lp = MomentSimplex(pts[:, 0], pts[:, 1], ub, cop)
    lp.maximise(rng.normal(size=len(pts)))
    k = 6
    objective = rng.normal(size=(k, len(pts)))
    x, y, cap = np.tile(pts[:, 0], (k, 1)), np.tile(pts[:, 1], (k, 1)), np.tile(ub, (k, 1))
    x[:, -2:] = rng.uniform(-0.1, 0.1, (k, 1))
    y[:, -2:] = rng.uniform(-0.1, 0.1, (k, 1))
    cap[:, -2:] = np.where(rng.random((k, 1)) < 0.5, 0.0, ub[-1])
    bounds = lp.upper_bounds(objective, lp.duals(), x, y, cap)
    for r in range(k):
        ref = _highs_max(objective[r], np.column_stack([x[r], y[r]]), cap[r], cop)
        assert bounds[r] >= ref - 1e-12

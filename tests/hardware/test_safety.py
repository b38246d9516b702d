"""The EGM safety checks, each on its own, and chained."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hardware.egm.safety import (
    SafetyFilter,
    clamp_to_limits,
    finite_or_hold,
    joint_bounds,
    limit_step,
    speed_bounds,
    states_ok,
)

LOWER = np.array([-3.1416, -1.5708, -4.0143, -3.4907, -2.0071, -6.9813])
UPPER = np.array([3.1416, 1.9199, 0.8727, 3.4907, 2.0071, 6.9813])
RATED = np.array([3.4907, 3.4907, 4.5379, 6.2832, 6.2832, 7.854])
MARGIN = math.radians(1.0)


def test_bounds_shrink_by_the_margin_and_speeds_scale():
    lo, hi = joint_bounds(LOWER, UPPER, MARGIN)
    assert np.allclose(lo, LOWER + MARGIN) and np.allclose(hi, UPPER - MARGIN)
    lo, hi = joint_bounds([0.0], [0.01], 0.1)
    assert lo[0] == hi[0] == 0.005
    assert np.allclose(speed_bounds(RATED, 0.25), RATED / 4)


def test_non_finite_targets_hold_the_last_one():
    hold = np.ones(6)
    for bad in ([np.nan] * 6, [1, 2, 3, np.inf, 5, 6], [1, 2, 3]):
        assert np.array_equal(finite_or_hold(np.array(bad, float), hold), hold)
    assert np.array_equal(finite_or_hold(np.zeros(6), hold), np.zeros(6))


def test_clamp_and_step():
    lo, hi = joint_bounds(LOWER, UPPER, MARGIN)
    assert np.all(clamp_to_limits(UPPER + 1, lo, hi) == hi)
    q = limit_step(np.full(6, 1.0), np.zeros(6), 0.004, np.full(6, 0.5), 0.012)
    assert np.allclose(q, 0.002)
    q = limit_step(np.full(6, 1.0), np.zeros(6), 10.0, np.full(6, 0.5), 0.012)
    assert np.allclose(q, 0.006)  # a gap allows no jump
    assert np.array_equal(limit_step(np.ones(6), np.zeros(6), math.nan, np.ones(6), 1), np.zeros(6))


def test_states():
    assert states_ok(1, 3, 2) == "" and states_ok(1, 3, 0) == ""
    assert states_ok(2, 3, 2) == "motors off"
    assert states_ok(1, 2, 2) == "EGM not running"
    assert states_ok(1, 3, 1) == "RAPID stopped"


joints = st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), min_size=6,
                  max_size=6)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(joints, st.floats(0.0, 0.05)), min_size=1, max_size=40),
       st.lists(st.floats(-3, 3), min_size=6, max_size=6))
def test_every_output_is_finite_inside_the_limits_and_speed_bound(commands, measured):
    lo, hi = joint_bounds(LOWER, UPPER, MARGIN)
    v_max = speed_bounds(RATED, 0.25)
    f = SafetyFilter(lo, hi, v_max, 0.012)
    t = 0.0
    first = f.first(np.array(measured), t)
    assert np.allclose(first, clamp_to_limits(np.array(measured), lo, hi))
    last = first
    for wanted, dt in commands:
        t += dt
        q = f.step(np.array(wanted), np.array(measured), t)
        assert np.all(np.isfinite(q))
        assert np.all(q >= lo) and np.all(q <= hi)
        assert np.all(np.abs(q - last) <= v_max * dt + 1e-12)
        last = q

"""The pulling planner: Dubins CSC paths, the box QP, control-limited DDP and the
choice among contact points (thesis section 2.5.3)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planning.pulling.ddp import PullCost, PullDynamics, box_qp, optimize_pull
from planning.pulling.dubins import csc_paths, discretize, shortest_csc
from planning.pulling.planner import (
    LEAVES_WORKSPACE,
    WIDE_BAND,
    ContactModel,
    PlannerSettings,
    plan_best_pull,
    plan_pull,
    rejection,
    select_pull,
)
from tests.planning.pulling.toy_bounds import Spread, Tractrix

# --- Dubins

poses = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-math.pi, math.pi))


@settings(max_examples=60, deadline=None)
@given(poses, poses, st.floats(0.05, 0.5))
def test_dubins_path_reaches_the_goal_pose(start, goal, radius):
    path = shortest_csc(np.array(start), np.array(goal), radius)
    end = path.sample(path.length)
    np.testing.assert_allclose(end[:2], goal[:2], atol=1e-9)
    assert math.remainder(end[2] - goal[2], 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    assert path.length >= math.dist(start[:2], goal[:2]) - 1e-9


@settings(max_examples=30, deadline=None)
@given(poses, poses)
def test_every_csc_word_reaches_the_goal_shortest_first(start, goal):
    paths = csc_paths(np.array(start), np.array(goal), 0.1)
    assert 2 <= len(paths) <= 4 and len({p.word for p in paths}) == len(paths)
    assert [p.length for p in paths] == sorted(p.length for p in paths)
    for path in paths:
        np.testing.assert_allclose(path.sample(path.length)[:2], goal[:2], atol=1e-9)


def test_dubins_closed_forms():
    straight = shortest_csc(np.array([0, 0, 0.3]), np.array([math.cos(0.3), math.sin(0.3), 0.3]),
                            0.2)
    assert straight.length == pytest.approx(1.0)
    u_turn = shortest_csc(np.array([0, 0, 0]), np.array([0, 0.4, math.pi]), 0.2)
    assert u_turn.length == pytest.approx(math.pi * 0.2) and u_turn.word in ("LSL", "LSR")


def test_discretized_path_is_equal_chords():
    path = shortest_csc(np.array([0, 0, 0]), np.array([0.5, 0.5, 2.0]), 0.15)
    points, controls = discretize(path, 25)
    assert np.ptp(controls[:, 0]) < 0.01 * controls[0, 0] + 1e-12
    rebuilt = points[0] + np.cumsum(
        controls[:, :1] * np.column_stack([np.cos(controls[:, 1]), np.sin(controls[:, 1])]),
        axis=0)
    np.testing.assert_allclose(rebuilt, points[1:], atol=1e-12)


# --- Box QP against brute force over active sets


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 10**6))
def test_box_qp_matches_active_set_enumeration(seed):
    rng = np.random.default_rng(seed)
    M = rng.normal(size=(3, 3))
    H = M @ M.T + 0.1 * np.eye(3)
    g = rng.normal(size=3) * 3
    lo, hi = -rng.uniform(0.1, 1, 3), rng.uniform(0.1, 1, 3)
    x, _ = box_qp(H, g, lo, hi, np.zeros(3))
    best = math.inf
    for fixed in itertools.product((None, "lo", "hi"), repeat=3):
        y = np.zeros(3)
        free = [i for i in range(3) if fixed[i] is None]
        for i in range(3):
            y[i] = lo[i] if fixed[i] == "lo" else hi[i] if fixed[i] == "hi" else 0
        if free:
            rest = [i for i in range(3) if i not in free]
            y[free] = np.linalg.solve(H[np.ix_(free, free)], -(g[free] + H[np.ix_(free, rest)]
                                                              @ y[rest]))
        if np.all(y >= lo - 1e-12) and np.all(y <= hi + 1e-12):
            best = min(best, 0.5 * y @ H @ y + g @ y)
    assert 0.5 * x @ H @ x + g @ x == pytest.approx(best, abs=1e-9)
    assert np.all(x >= lo) and np.all(x <= hi)


# --- Dynamics and DDP


def test_dynamics_jacobians_match_finite_differences():
    dyn = PullDynamics(Tractrix(0.05), Tractrix(0.08))
    x, c = np.array([0.1, -0.2, 0.7, 0.4, 0.3]), np.array([0.02, 1.1])
    A, B = dyn.jacobians(x, c)
    eps = 1e-7
    for i in range(5):
        e = np.zeros(5)
        e[i] = eps
        np.testing.assert_allclose((dyn.step(x + e, c) - dyn.step(x - e, c)) / (2 * eps), A[:, i],
                                   atol=1e-6)
    for j in range(2):
        e = np.zeros(2)
        e[j] = eps
        np.testing.assert_allclose((dyn.step(x, c + e) - dyn.step(x, c - e)) / (2 * eps), B[:, j],
                                   atol=1e-6)


def test_straight_pull_follows_the_tractrix():
    """Pulling straight (phi = 0) from theta0, tan(rho/2) = tan(rho0/2) exp(-s/r)."""
    r, theta0, s = 0.05, 2.0, 0.2
    dyn = PullDynamics(Tractrix(r), Tractrix(r))
    states = dyn.rollout(np.array([0, 0, theta0, theta0, 0]), np.tile([1e-4, 0.0], (2000, 1)))
    rho0 = theta0 + math.pi
    rho = 2 * math.atan(math.tan(math.remainder(rho0, 2 * math.pi) / 2) * math.exp(-s / r))
    assert math.remainder(states[-1, 2] + math.pi - rho, 2 * math.pi) == pytest.approx(0, abs=1e-3)
    assert states[-1, 4] == pytest.approx(s)


def test_ddp_reaches_the_target_within_control_limits():
    dyn = PullDynamics(Tractrix(0.04), Tractrix(0.04))
    x0 = np.array([0.0, 0.0, math.pi, math.pi, 0.0])  # cop behind the contact, heading +x
    controls = np.tile([0.02, 0.0], (20, 1))
    target = np.array([0.3, 0.15, math.pi + 0.8, math.pi + 0.8])
    lower, upper = np.array([0.0, -2 * math.pi]), np.array([0.04, 2 * math.pi])
    result = optimize_pull(dyn, PullCost(), x0, controls, target, lower, upper)
    assert all(b <= a + 1e-12 for a, b in zip(result.costs, result.costs[1:], strict=False))
    assert np.all(result.controls >= lower) and np.all(result.controls <= upper)
    final = result.states[-1]
    assert math.dist(final[:2], target[:2]) < 0.005
    assert abs(final[2] - target[2]) < math.radians(3)
    # The states are the rollout of the controls: the plan is dynamically consistent.
    np.testing.assert_allclose(dyn.rollout(x0, result.controls), result.states)


# --- The planner


def _model(contact=(0.03, 0.02), r_upper=0.03, r_lower=0.03) -> ContactModel:
    return ContactModel(np.array(contact), np.zeros(2), Tractrix(r_upper), Tractrix(r_lower))


def test_plan_pull_reaches_the_goal_pose():
    model = _model()
    start, goal = np.array([0.5, 0.05, 0.0]), np.array([0.62, 0.22, 1.2])
    plan = plan_pull(model, start, goal)
    np.testing.assert_allclose(plan.waypoints[0], model.contact_in_world(start))
    assert math.dist(plan.waypoints[-1], model.contact_in_world(goal)) < 0.005
    lower, upper = plan.yaw_bounds
    for theta in (lower, upper):
        final = model.pose_from_contact(plan.waypoints[-1], theta)
        assert abs(math.remainder(final[2] - goal[2], 2 * math.pi)) < math.radians(4)
        assert math.dist(final[:2], goal[:2]) < 0.006


def test_more_initializations_never_raise_the_cost():
    model = _model()
    start, goal = np.array([0.55, 0.17, -2.0]), np.array([0.64, 0.19, 0.68])
    one = plan_pull(model, start, goal, PlannerSettings(initializations=1))
    three = plan_pull(model, start, goal, PlannerSettings(initializations=3))
    assert three.cost <= one.cost + 1e-9


def test_contact_model_pose_round_trip():
    model = _model(contact=(0.01, -0.02))
    pose = np.array([0.3, -0.1, 2.5])
    theta = pose[2] + model.cop_angle
    np.testing.assert_allclose(model.pose_from_contact(model.contact_in_world(pose), theta), pose)


def test_best_pull_picks_the_cheapest_plan_in_the_workspace():
    models = [_model((0.03, 0.02)), _model((-0.03, 0.02)), _model((0.0, -0.02))]
    start, goal = np.array([0.5, 0.05, 0.0]), np.array([0.6, 0.2, 0.8])
    quick = PlannerSettings(iterations=100, fallback_initializations=2)  # no extra starts
    plans = [plan_pull(m, start, goal, quick, i) for i, m in enumerate(models)]
    best = plan_best_pull(models, start, goal, quick)
    assert best.cost == pytest.approx(min(p.cost for p in plans))
    assert plan_best_pull(models, start, goal, quick, workspace=(2.0, 3.0, 2.0, 3.0)) is None


# --- Executing only convergent plans (a narrow predicted final band, Proposition 2.6)

def _uneven(contact) -> ContactModel:
    return ContactModel(np.array(contact), np.zeros(2), Spread(0.03, 4.0, 1), Spread(0.03, 4.0, -1))


WORKSPACE = (0.39, 0.70, -0.076, 0.35)
# The band [l, u] narrows only on long enough pulls.
UNEVEN = [_uneven((0.03, 0.02)), _uneven((-0.03, -0.02))]
in_workspace = st.tuples(st.floats(0.45, 0.64), st.floats(-0.02, 0.29),
                         st.floats(-math.pi, math.pi))


def _replayed_band(model: ContactModel, plan) -> float:
    """|u_N - l_N| re-integrated with (2.29-2.30) from the controls read off the waypoints
    (the bounds are 2 pi-periodic in the heading, so atan2's branch does not matter)."""
    steps = np.diff(plan.waypoints, axis=0)
    controls = np.column_stack([np.hypot(steps[:, 0], steps[:, 1]),
                                np.arctan2(steps[:, 1], steps[:, 0])])
    states = PullDynamics(model.upper, model.lower).rollout(plan.states[0], controls)
    return abs(float(states[-1, 2] - states[-1, 3]))


@settings(max_examples=3, deadline=None)
@given(in_workspace, in_workspace, st.sampled_from([1.0, 10.0]))
def test_only_the_cheapest_plan_with_a_narrow_band_is_executed(start, goal, band_deg):
    quick = PlannerSettings(iterations=25, max_final_band=math.radians(band_deg))
    selection = select_pull(UNEVEN, np.array(start), np.array(goal), quick, WORKSPACE)
    allowed = [p for p in selection.candidates
               if p.in_workspace and p.final_band <= math.radians(band_deg)]
    if selection.plan is None:
        assert not allowed and selection.reason.startswith("every plan")
        return
    assert rejection(selection.plan, quick) == ""
    assert selection.plan.cost == min(p.cost for p in allowed)
    # The band is what the dynamics predict along the executed path.
    model = UNEVEN[selection.plan.contact_index]
    assert selection.plan.final_band == pytest.approx(_replayed_band(model, selection.plan),
                                                      abs=1e-6)


def test_no_narrow_plan_tries_every_start_and_says_why():
    start, goal = np.array([0.5, 0.05, 0.0]), np.array([0.6, 0.2, 0.8])
    quick = PlannerSettings(iterations=25, max_final_band=1e-9)
    selection = select_pull(UNEVEN, start, goal, quick, WORKSPACE, ["hole_a", "hole_b"])
    assert selection.plan is None
    for i, m in enumerate(UNEVEN):  # every CSC word of the contact's path, shortest first
        ends = [np.append(m.contact_in_world(p), p[2] + m.cop_angle - math.pi)
                for p in (start, goal)]
        words = len(csc_paths(*ends, quick.turning_radius))
        assert sum(p.contact_index == i for p in selection.candidates) == min(words, 4) > 2
    assert {rejection(p, quick) for p in selection.candidates} <= {WIDE_BAND, LEAVES_WORKSPACE}
    narrowest = min((p for p in selection.candidates if p.in_workspace),
                    key=lambda p: p.final_band)
    assert WIDE_BAND in selection.reason
    assert f"{math.degrees(narrowest.final_band):.1f} deg at hole_" in selection.reason
    # Without a band limit the first two starts suffice and the cheapest plan is kept.
    loose = PlannerSettings(iterations=25, max_final_band=None)
    kept = select_pull(UNEVEN, start, goal, loose, WORKSPACE)
    assert len(kept.candidates) == 2 * len(UNEVEN)
    assert kept.plan.cost == min(p.cost for p in kept.candidates if p.in_workspace)

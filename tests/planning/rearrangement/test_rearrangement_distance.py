"""Distance functions (thesis eqs. 3.2-3.4) against hand-computed cases."""

import itertools
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from planning.rearrangement.distance import (
    assignment_distance,
    linear_assignment,
    weighted_distances,
    weighted_euclidean,
    wrap_symmetric,
)
from planning.rearrangement.objective import Objective, Term


def test_wrap_by_radial_symmetry():
    assert math.isclose(wrap_symmetric(np.pi / 2 - 0.1, 4), -0.1)
    assert math.isclose(wrap_symmetric(np.pi / 2 + 0.1, 4), 0.1)
    assert math.isclose(wrap_symmetric(np.pi - 0.1, 2), -0.1)
    assert math.isclose(wrap_symmetric(np.pi - 0.1, 1), np.pi - 0.1)
    assert math.isclose(wrap_symmetric(2 * np.pi + 0.3, 1), 0.3)


def test_weighted_euclidean_by_hand():
    poses = np.array([[3.0, 4.0, 0.0], [1.0, 1.0, np.pi / 2 + 0.2]])
    goals = np.zeros((2, 3))
    # ||(3, 4, 0)|| = 5; (0, 0, 0.2 wrapped) * [1, 1, 5] -> sqrt(2 + 1).
    assert np.allclose(weighted_distances(poses, goals, [1, 1, 5], 4), [5.0, math.sqrt(3.0)])
    assert math.isclose(weighted_euclidean(poses, goals, [1, 1, 0], 4), 5 + math.sqrt(2))


def test_square_turned_by_a_quarter_is_at_its_goal():
    pose = np.array([[2.0, 0.0, np.pi / 2]])
    assert math.isclose(weighted_euclidean(pose, [[2.0, 0.0, 0.0]], [1, 1, 10], 4), 0.0,
                        abs_tol=1e-12)
    assert weighted_euclidean(pose, [[2.0, 0.0, 0.0]], [1, 1, 10], 2) > 15


def test_assignment_finds_the_best_permutation():
    goals = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0]])
    poses = goals[[2, 0, 1]] + [0.5, 0.0, 0.0]
    assigned, d = linear_assignment(poses, goals, [1, 1, 0], 4)
    assert assigned.tolist() == [2, 0, 1]
    assert np.allclose(d, 0.5)
    brute = min(sum(np.linalg.norm(poses[i, :2] - goals[p[i], :2]) for i in range(3))
                for p in itertools.permutations(range(3)))
    assert math.isclose(assignment_distance(poses, goals, [1, 1, 0], 4), brute)


def test_assignment_is_not_greedy():
    # Object 0 taking its nearest goal first would cost 2 + 4 = 6; the best bijection costs 2.
    poses = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    goals = np.array([[-1.0, 0.0, 0.0], [3.0, 0.0, 0.0]])
    assert math.isclose(assignment_distance(poses, goals, [1, 1, 0], 4), 2.0)


poses_strategy = st.lists(
    st.tuples(st.floats(-20, 20), st.floats(-20, 20), st.floats(-7, 7)), min_size=2, max_size=7)


@settings(max_examples=40, deadline=None)
@given(poses_strategy, st.randoms(use_true_random=False))
def test_relabelling_identical_objects_keeps_the_cost(poses, rnd):
    poses = np.array(poses)
    goals = np.column_stack([np.arange(len(poses)) * 5.0, np.zeros(len(poses)),
                             np.zeros(len(poses))])
    order = list(range(len(poses)))
    rnd.shuffle(order)
    before = assignment_distance(poses, goals, [1, 1, 2], 4)
    assert math.isclose(assignment_distance(poses[order], goals, [1, 1, 2], 4), before,
                        rel_tol=1e-9, abs_tol=1e-9)
    assert math.isclose(assignment_distance(poses, goals[order[::-1]], [1, 1, 2], 4), before,
                        rel_tol=1e-9, abs_tol=1e-9)


@settings(max_examples=30, deadline=None)
@given(poses_strategy)
def test_objective_sums_terms_and_tests_tolerance(poses):
    poses = np.array(poses)
    n = len(poses)
    terms = (Term("euclidean", np.array([0]), np.zeros((1, 3)), np.array([1.0, 1, 0]), 1.0),
             Term("assignment", np.arange(1, n), poses[1:][::-1] + [0.05, 0, 0],
                  np.array([1.0, 1, 0]), 0.1))
    ev = Objective(terms, np.full(n, 4)).evaluate(poses)
    assert math.isclose(ev.cost, np.hypot(*poses[0, :2]) + 0.05 * (n - 1), rel_tol=1e-6)
    assert ev.at_goal[1:].all()
    assert ev.at_goal[0] == (np.hypot(*poses[0, :2]) <= 1.0)


@settings(max_examples=40, deadline=None)
@given(poses_strategy, st.floats(0.0, 5.0))
def test_miss_penalty_adds_its_value_per_object_outside_its_tolerance(poses, penalty):
    # Oracle: the thesis' Dist(x) (penalty 0) plus the penalty times the objects whose
    # distance is above the tolerance, for a state and along a trajectory (costs()).
    poses = np.array(poses)
    n = len(poses)
    goals = np.zeros((n, 3))

    def objective(p: float) -> Objective:
        return Objective((Term("euclidean", np.arange(n), goals, np.array([1.0, 1, 0]), 1.0,
                               penalty=p),), np.full(n, 4))

    plain, shaped = objective(0.0).evaluate(poses), objective(penalty).evaluate(poses)
    misses = int(np.sum(np.hypot(poses[:, 0], poses[:, 1]) > 1.0))
    assert math.isclose(shaped.cost, plain.cost + penalty * misses, rel_tol=1e-9, abs_tol=1e-9)
    assert np.array_equal(shaped.at_goal, plain.at_goal)
    assert np.allclose(shaped.distances, plain.distances)
    trajectory = np.stack([poses, poses * 0.5, poses * 2.0])
    expected = [objective(penalty).evaluate(state).cost for state in trajectory]
    assert np.allclose(objective(penalty).costs(trajectory), expected)

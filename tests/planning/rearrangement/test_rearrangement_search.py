"""Steering (eq. 3.1), the annealing schedule, ILS (Algorithm 2) and a small problem solved
end to end."""

import dataclasses as dc
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planning.rearrangement import search
from planning.rearrangement.actions import Action
from planning.rearrangement.box2d_sim import Box2DPushSim
from planning.rearrangement.instance import make_instance
from planning.rearrangement.objective import Objective, Term
from planning.rearrangement.planner import plan
from planning.rearrangement.rollout import PushResult
from planning.rearrangement.shapes import separations
from planning.rearrangement.steering import (
    Placed,
    rollout,
    steer,
    undisturbed_prefix,
    valid_prefix,
)
from systems.rearrangement.problem_files import load_problem

TWO_BLOCKS = """
name: two-blocks
workspace: {size: [40, 40], margin: 2}
objects:
  - {name: block, count: 2, poses: [[-6, 3, 0.2], [5, -4, 0]]}
goals:
  - kind: assignment
    object_class: block
    goals: [[6, 6, 0], [-6, -6, 0]]
    weights: [1, 1, 0]
    tolerance: 0.5
planner: {time_limit: 20}
"""
BOUNDS = np.array([[-18.0, -18.0], [18.0, 18.0]])


def one_block_objective(goal_x: float) -> Objective:
    term = Term("euclidean", np.array([0]), np.array([[goal_x, 0.0, 0.0]]),
                np.array([1.0, 1.0, 0.0]), 0.1)
    return Objective((term,), np.array([4]))


def test_steering_returns_the_closest_recorded_state():
    xs = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    states = np.zeros((6, 1, 3))
    states[:, 0, 0] = xs
    result = PushResult(xs, states)
    assert steer(result, one_block_objective(2.9)) == 3
    assert steer(result, one_block_objective(-1.0)) == 0


def test_greedy_push_stops_at_the_goal_and_a_random_one_goes_on():
    sim = Box2DPushSim(np.array([[4.0, 4.0]]), (0.5, 3.0))
    objective = one_block_objective(6.0)
    start = np.zeros((1, 3))
    greedy = Action(np.array([-2.5, 0.0]), np.array([1.0, 0.0]), 15.0, True, 0)
    step = rollout(sim, objective, start, greedy, BOUNDS)
    assert abs(step.state[0, 0] - 6.0) < 0.1
    assert step.action.distance < 10.0
    random = rollout(sim, objective, start, dc.replace(greedy, greedy=False), BOUNDS)
    assert random.state[0, 0] > 10.0
    assert math.isclose(random.action.distance, 15.0)
    # Replaying the executed (cut) greedy push reproduces the predicted state exactly.
    again = rollout(sim, objective, start, dc.replace(step.action, greedy=False), BOUNDS)
    assert np.array_equal(again.state, step.state)


def test_greedy_push_away_from_the_goal_does_nothing():
    sim = Box2DPushSim(np.array([[4.0, 4.0]]), (0.5, 3.0))
    action = Action(np.array([-2.5, 0.0]), np.array([1.0, 0.0]), 10.0, True, 0)
    assert rollout(sim, one_block_objective(-6.0), np.zeros((1, 3)), action, BOUNDS) is None


def test_push_stops_before_a_block_leaves_the_in_bounds_area():
    states = np.zeros((4, 1, 3))
    states[:, 0, 0] = [16.0, 17.0, 18.5, 19.0]
    cut = valid_prefix(PushResult(np.arange(4.0), states), BOUNDS)
    assert len(cut.states) == 2


def test_a_block_resting_on_the_edge_does_not_cut_every_push():
    # Block 1 sits a hair outside the edge (numerical jitter when contacts are rebuilt) and
    # jitters a little further out while block 0 is pushed: the push goes on in full.
    states = np.zeros((4, 2, 3))
    states[:, 0, 0] = [0.0, 1.0, 2.0, 3.0]
    states[:, 1, 0] = [18.000002, 18.004, 18.006, 18.006]
    assert len(valid_prefix(PushResult(np.arange(4.0), states), BOUNDS).states) == 4
    # ... but a push that moves it clearly further out stops there.
    states[2:, 1, 0] = 18.5
    assert len(valid_prefix(PushResult(np.arange(4.0), states), BOUNDS).states) == 2


def test_a_block_outside_may_be_pushed_back_in():
    states = np.zeros((4, 1, 3))
    states[:, 0, 0] = [18.6, 18.4, 18.1, 17.8]
    assert len(valid_prefix(PushResult(np.arange(4.0), states), BOUNDS).states) == 4


def test_push_next_to_a_block_on_the_in_bounds_edge_is_not_cut():
    # Three touching blocks in a row, the first centred on the in-bounds edge. Sliding the
    # third one down nudges the first ~0.015 further out (contacts pushed apart); the push
    # must still run to the goal rather than be cut at its first step.
    sim = Box2DPushSim(np.full((3, 2), 4.0), (0.5, 3.0))
    poses = np.array([[-17.9999, 0.0, 0.0], [-13.9999, 0.0, 0.0], [-9.9999, 0.0, 0.0]])
    term = Term("euclidean", np.array([2]), np.array([[-10.0, -5.0, 0.0]]),
                np.array([1.0, 1.0, 0.0]), 0.1)
    objective = Objective((term,), np.full(3, 4))
    action = Action(np.array([-10.0, 2.3]), np.array([0.0, -1.0]), 8.0, True, 2)
    step = rollout(sim, objective, poses, action, BOUNDS)
    assert step is not None and abs(step.state[2, 1] + 5.0) < 0.1
    assert -18.0 - 1e-3 * 36 < step.state[0, 0] < -18.0


def test_annealing_schedule():
    assert math.isclose(search.annealing_epsilon(1, 1.7), 1 / (1 + math.exp(1 / 1.7)))
    eps = [search.annealing_epsilon(i, 1.7) for i in range(1, 12)]
    assert all(a > b for a, b in zip(eps, eps[1:], strict=False)) and eps[0] < 0.5


def test_small_problem_solved_end_to_end(tmp_path: Path):
    path = tmp_path / "two.yaml"
    path.write_text(TWO_BLOCKS)
    instance = make_instance(load_problem(path))
    result = plan(instance, "ils", seed=3, time_limit=20)
    assert result.success
    assert np.allclose(result.states[0], instance.initial)
    costs = [t[1] for t in result.trace]
    assert costs[-1] < costs[0]


def test_ils_never_accepts_a_worse_sequence(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    path = tmp_path / "two.yaml"
    path.write_text(TWO_BLOCKS)
    instance = make_instance(load_problem(path))
    real = search.local_search
    proposed: list[float] = []

    def spy(ctx, poses, evaluation):
        steps = real(ctx, poses, evaluation)
        if steps:
            proposed.append(min(s.evaluation.cost for s in steps) - evaluation.cost)
        return steps

    monkeypatch.setattr(search, "local_search", spy)
    result = plan(instance, "ils", seed=5, time_limit=3)
    costs = [t[1] for t in result.trace]
    assert all(b < a for a, b in zip(costs, costs[1:], strict=False))
    step_costs = [instance.objective.cost(instance.initial)]
    step_costs += [s.evaluation.cost for s in result.steps]
    assert min(step_costs) == pytest.approx(costs[-1])
    assert any(p >= 0 for p in proposed) or result.success  # worse proposals were made...
    assert len(costs) - 1 == sum(p < 0 for p in proposed)  # ...and only better ones kept


def test_egreedy_on_a_shipped_problem():
    instance = make_instance(load_problem("separate"))
    result = plan(instance, "egreedy", seed=0, time_limit=20)
    assert result.success
    assert result.seconds < 20


CORNER = """
name: corner
workspace: {size: [40, 40], margin: 2}
objects:
  - {name: block, count: 2, poses: [[-15.9, -15.9, 0], [10, 10, 0]]}
goals:
  - kind: euclidean
    object_class: block
    goals: [[-9, 9, 0], [10, 10, 0]]
    weights: [1, 1, 0]
    tolerance: 1
planner: {time_limit: 20}
"""


def test_objects_stay_inside_the_in_bounds_area_and_can_leave_a_corner(tmp_path: Path):
    path = tmp_path / "corner.yaml"
    path.write_text(CORNER)
    instance = make_instance(load_problem(path))
    ctx = search.SearchContext(instance, Box2DPushSim(instance.sizes, (0.5, 3.0)),
                               np.random.default_rng(0), math.inf)
    # Centres 2 (half a block) inside the 36 x 36 in-bounds area: bodies stay inside it.
    assert np.allclose(ctx.centre_bounds, [[-16.0, -16.0], [16.0, 16.0]])
    evaluation = instance.objective.evaluate(instance.initial)
    steps = [search.policy_step(ctx, instance.initial, evaluation, 0.0, ctx.scene)
             for _ in range(30)]
    moved = [s for s in steps if s is not None]
    # The pusher fits into the band behind the block in the corner and pushes it out ...
    assert moved and min(s.evaluation.cost for s in moved) < evaluation.cost - 1.0
    # ... and random pushes toward the edge stop with the block's body still inside.
    for _ in range(30):
        s = search.policy_step(ctx, instance.initial, evaluation, 1.0, ctx.scene)
        if s is not None:
            assert np.all(s.state[:, :2] >= ctx.centre_bounds[0] - 0.04)
            assert np.all(s.state[:, :2] <= ctx.centre_bounds[1] + 0.04)


def _two_in_a_row() -> tuple[Box2DPushSim, Objective, np.ndarray, Action]:
    """Block 0 pushed along +x into block 1, which sits at its goal 5 ahead."""
    sim = Box2DPushSim(np.full((2, 2), 4.0), (0.5, 3.0))
    poses = np.array([[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]])
    terms = (Term("euclidean", np.array([0]), np.array([[12.0, 0.0, 0.0]]),
                  np.array([1.0, 1.0, 0.0]), 0.1),
             Term("euclidean", np.array([1]), np.array([[5.0, 0.0, 0.0]]),
                  np.array([1.0, 1.0, 0.0]), 0.1))
    action = Action(np.array([-2.5, 0.0]), np.array([1.0, 0.0]), 10.0, False, 0)
    return sim, Objective(terms, np.full(2, 4)), poses, action


def test_a_push_is_cut_before_it_moves_a_placed_block():
    sim, objective, poses, action = _two_in_a_row()
    free = rollout(sim, objective, poses, action, BOUNDS)
    assert free.state[1, 0] > 8.0  # Box2D: block 0 shoves block 1 on
    placed = Placed(np.array([False, True]), np.full((2, 2), 4.0), 0.05)
    kept = rollout(sim, objective, poses, action, BOUNDS, placed)
    # Stopped where block 0 meets block 1 (1 apart): block 1 within the tolerance, block 0
    # advanced by the gap, plus that tolerance and Box2D's contact slop (0.1 in all).
    assert abs(kept.state[1, 0] - 5.0) <= 0.05 and abs(kept.state[1, 1]) <= 0.05
    assert 0.5 < kept.state[0, 0] <= 1.1
    assert kept.action.distance < action.distance
    # Replaying the cut push reproduces its state (what the executor will send).
    again = rollout(sim, objective, poses, kept.action, BOUNDS)
    assert np.allclose(again.state, kept.state)


def test_undisturbed_prefix_counts_turns_as_arc_length():
    states = np.zeros((3, 1, 3))
    states[:, 0, 2] = [0.0, 0.01, 0.05]
    result = PushResult(np.arange(3.0), states)
    for mask, kept in (([True], 2), ([False], 3)):
        placed = Placed(np.array(mask), np.full((1, 2), 2.0 * np.sqrt(2.0)), 0.05)
        assert len(undisturbed_prefix(result, placed).states) == kept



def _corners(pose: np.ndarray, half: np.ndarray) -> np.ndarray:
    c, s = np.cos(pose[2]), np.sin(pose[2])
    u, w = np.array([c, s]), np.array([-s, c])
    return np.array([pose[:2] + a * half[0] * u + b * half[1] * w
                     for a, b in ((1, 1), (-1, 1), (-1, -1), (1, -1))])


def _polygon_distance(p: np.ndarray, q: np.ndarray) -> float:
    """Brute force: the least distance between the boundaries' densely sampled points."""
    def dense(c):
        return np.concatenate([np.linspace(c[i], c[(i + 1) % 4], 400) for i in range(4)])
    a, b = dense(p), dense(q)
    return float(np.min(np.linalg.norm(a[:, None] - b[None], axis=-1)))


@settings(max_examples=40, deadline=None)
@given(st.floats(-0.5, 0.5), st.floats(-3.0, 3.0), st.floats(4.2, 8.0), st.floats(-0.2, 0.2))
def test_separations_bound_the_distance_and_are_exact_face_to_face(tilt, slide, apart, turn):
    size, half = np.array([4.0, 4.0]), np.array([2.0, 2.0])
    a = np.array([0.0, 0.0, turn])
    b = np.array([apart, slide, tilt])
    gap = float(separations(a, b, size, size))
    true = _polygon_distance(_corners(a, half), _corners(b, half))
    assert gap <= true + 0.02
    if tilt == turn == 0.0:
        assert gap == pytest.approx(apart - 4.0)


def test_keep_clear_stops_a_push_short_of_a_placed_block():
    sim, objective, poses, action = _two_in_a_row()
    sizes = np.full((2, 2), 4.0)
    placed = Placed(np.array([False, True]), sizes, 0.05, 0.6)
    kept = rollout(sim, objective, poses, action, BOUNDS, placed)
    gap = float(separations(kept.state[0], kept.state[1], sizes[0], sizes[1]))
    assert 0.6 - 1e-9 <= gap < 0.75 and np.allclose(kept.state[1], poses[1], atol=1e-3)
    # A block that starts nearer than the clearance may not come nearer.
    near = poses.copy()
    near[0, 0] = 0.7
    back = Action(np.array([near[0, 0] - 2.3, 0.0]), np.array([1.0, 0.0]), 2.0, False, 0)
    step = rollout(sim, objective, near, back, BOUNDS, placed)
    assert step is None or step.state[0, 0] <= near[0, 0] + 0.05


WALLED = """
name: walled
workspace: {size: [40, 40], margin: 2}
objects:
  - {name: free, count: 1, poses: [[0, 0, 0]]}
  - {name: placed, count: 4, poses: [[5, 0, 0], [0, 5.5, 0.3], [-10, 0, 0], [0, -16, 0]]}
goals:
  - {kind: euclidean, object_class: free, goals: [[12, 12, 0]], weights: [1, 1, 0],
     tolerance: 0.5}
  - kind: assignment
    object_class: placed
    goals: [[5, 0, 0], [0, 5.5, 0.3], [-10, 0, 0], [0, -16, 0]]
    weights: [1, 1, 0]
    tolerance: 0.5
planner: {time_limit: 20}
"""


def walled_instance(tmp_path: Path):
    path = tmp_path / "walled.yaml"
    path.write_text(WALLED)
    return make_instance(load_problem(path))


def test_walls_are_the_placed_blocks_near_a_free_one(tmp_path: Path):
    instance = walled_instance(tmp_path)
    poses, sizes = instance.initial, instance.sizes
    at_goal = instance.objective.evaluate(poses).at_goal
    assert at_goal.tolist() == [False, True, True, True, True]
    # Gaps to the free block: 1 (face to face), ~0.4 (turned), 6 and 12.
    gaps = [_polygon_distance(_corners(poses[0], sizes[0] / 2), _corners(p, s / 2))
            for p, s in zip(poses[1:], sizes[1:], strict=True)]
    assert gaps[0] == pytest.approx(1.0, abs=0.02) and gaps[1] < 1.0 and min(gaps[2:]) > 5.9
    assert search.walls(poses, sizes, at_goal, 2.0).tolist() == [1, 2]
    assert search.walls(poses, sizes, at_goal, 7.0).tolist() == [1, 2, 3]
    assert search.walls(poses, sizes, np.ones(5, bool), 7.0).tolist() == []
    assert search.walls(poses, sizes, np.zeros(5, bool), 7.0).tolist() == []


@settings(max_examples=15, deadline=None)
@given(st.lists(st.tuples(st.floats(-12, 12), st.floats(-12, 12), st.floats(-0.8, 0.8)),
                min_size=2, max_size=5), st.floats(0.2, 4.0))
def test_every_block_nearer_than_the_gap_is_a_wall(blocks, gap):
    poses = np.array(blocks)
    sizes = np.full((len(poses), 2), 4.0)
    at_goal = np.arange(len(poses)) % 2 == 1
    found = set(search.walls(poses, sizes, at_goal, gap).tolist())
    for i in np.flatnonzero(at_goal):
        near = min(_polygon_distance(_corners(poses[i], sizes[i] / 2),
                                     _corners(poses[j], sizes[j] / 2))
                   for j in np.flatnonzero(~at_goal))
        if near < gap - 0.02:  # separations never exceed the distance (SAT)
            assert i in found


def _sampled_targets(instance, dislodge: float, greedy: bool, monkeypatch) -> list[int]:
    targets: list[int] = []
    real = search.sample_action

    def spy(scene, poses, target, *args):
        targets.append(int(target))
        return real(scene, poses, target, *args)

    monkeypatch.setattr(search, "sample_action", spy)
    sim = Box2DPushSim(instance.sizes, tuple(instance.pusher_size))
    ctx = search.SearchContext(instance, sim, np.random.default_rng(0), math.inf,
                               dislodge=dislodge)
    evaluation = instance.objective.evaluate(instance.initial)
    for _ in range(60):
        search.policy_step(ctx, instance.initial, evaluation, 0.5, ctx.scene, greedy)
    return targets


def test_dislodge_samples_random_actions_on_the_walls_only(tmp_path: Path, monkeypatch):
    instance = walled_instance(tmp_path)
    assert set(_sampled_targets(instance, 0.0, False, monkeypatch)) == {0}  # the thesis
    assert set(_sampled_targets(instance, 0.0, True, monkeypatch)) == {0}
    assert set(_sampled_targets(instance, 1.0, True, monkeypatch)) == {0}  # greedy: never
    assert set(_sampled_targets(instance, 1.0, False, monkeypatch)) == {1, 2}
    half = _sampled_targets(instance, 0.5, False, monkeypatch)
    assert set(half) == {0, 1, 2} and 15 < half.count(0) < 45

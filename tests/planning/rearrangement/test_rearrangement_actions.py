"""Object-centric action sampling (thesis 3.4.1): exact collision-free pre-push poses."""

import numpy as np
import pytest

from planning.rearrangement.actions import (
    GAP,
    OFFSET_SPREAD,
    Scene,
    blocking_intervals,
    free_backoff,
    sample_action,
)
from planning.rearrangement.shapes import overlaps

PUSHER = np.array([0.5, 3.0])
BOUNDS = np.array([[-20.0, -20.0], [20.0, 20.0]])


@pytest.mark.parametrize("seed", range(5))
def test_blocking_intervals_agree_with_the_overlap_test(seed):
    rng = np.random.default_rng(seed)
    m = 12
    poses = np.column_stack([rng.uniform(-10, 10, (m, 2)), rng.uniform(-np.pi, np.pi, m)])
    sizes = rng.uniform(1, 5, (m, 2))
    angle = rng.uniform(-np.pi, np.pi)
    direction = np.array([np.cos(angle), np.sin(angle)])
    base = rng.uniform(-5, 5, 2)
    intervals = blocking_intervals(base, direction, PUSHER, poses, sizes)
    for b in np.linspace(-20, 20, 161):
        start = base - b * direction
        hit = overlaps(np.array([*start, angle]), PUSHER, poses, sizes)
        inside = (intervals[:, 0] < b) & (b < intervals[:, 1])
        on_edge = np.min(np.abs(intervals - b), axis=1) < 1e-9
        assert np.array_equal(hit[~on_edge], inside[~on_edge])


def test_pusher_fits_into_a_narrow_gap_behind_the_target():
    # A block 0.35 short of its cell at x = 10, a placed neighbour at x = 5: the gap between
    # them (0.65) takes the 0.5-deep pusher, so the push from -x starts in the gap.
    poses = np.array([[9.65, 5.0, 0.0], [5.0, 5.0, 0.0]])
    sizes = np.full((2, 2), 4.0)
    direction = np.array([1.0, 0.0])
    nearest = 2.0 + PUSHER[0] / 2 + GAP * 4
    back = free_backoff(poses[0, :2], direction, PUSHER, poses, sizes, 0, nearest, GAP * 4)
    assert back == pytest.approx(nearest)
    start = poses[0, :2] - back * direction
    assert start[0] - PUSHER[0] / 2 > 7.0 and start[0] + PUSHER[0] / 2 < 7.65


def test_blocked_pre_push_pose_moves_behind_the_blocker():
    # The gap is too narrow (0.3), so the pusher starts just behind the neighbour, clear of it.
    poses = np.array([[9.3, 5.0, 0.0], [5.0, 5.0, 0.0]])
    sizes = np.full((2, 2), 4.0)
    direction = np.array([1.0, 0.0])
    nearest = 2.0 + PUSHER[0] / 2 + GAP * 4
    back = free_backoff(poses[0, :2], direction, PUSHER, poses, sizes, 0, nearest, GAP * 4)
    start = poses[0, :2] - back * direction
    assert start[0] + PUSHER[0] / 2 == pytest.approx(3.0 - GAP * 4)


def test_sampled_actions_start_collision_free_and_reach_the_target():
    rng = np.random.default_rng(3)
    poses = np.array([[0.0, 0.0, 0.0], [5.0, 0.2, 0.1], [-4.6, 0.0, 0.0], [0.3, 4.7, 0.0],
                      [0.0, -5.0, 0.3]])
    sizes = np.full((5, 2), 4.0)
    scene = Scene(sizes, PUSHER, BOUNDS, "nesw")
    found = 0
    for _ in range(200):
        action = sample_action(scene, poses, 0, np.array([0.0, 8.0, 0.0]), False, 4.0, rng)
        if action is None:
            continue
        found += 1
        angle = np.arctan2(action.direction[1], action.direction[0])
        assert not np.any(overlaps(np.array([*action.start, angle]), PUSHER, poses, sizes))
        # The pusher's sweep crosses the target's centre line within the pusher's width.
        rel = poses[0, :2] - action.start
        normal = np.array([-action.direction[1], action.direction[0]])
        assert abs(rel @ normal) < 2.0 + PUSHER[1] / 2
        assert rel @ action.direction > 0
    assert found > 100


@pytest.mark.parametrize("spread", [OFFSET_SPREAD, 0.2])
def test_offsets_keep_the_fence_across_the_target_centre_line(spread):
    rng = np.random.default_rng(4)
    poses = np.array([[0.0, 0.0, 0.0]])
    scene = Scene(np.full((1, 2), 4.0), PUSHER, BOUNDS, "nesw", offset_spread=spread)
    offsets = []
    for _ in range(300):
        action = sample_action(scene, poses, 0, np.array([5.0, 5.0, 0.0]), True, 20.0, rng)
        normal = np.array([-action.direction[1], action.direction[0]])
        offsets.append(float((action.start - poses[0, :2]) @ normal))
    offsets = np.array(offsets)
    largest = spread * (2.0 + PUSHER[1] / 2 - GAP * 4)
    assert np.all(np.abs(offsets) <= largest + 1e-9)
    assert np.all(np.abs(offsets) < PUSHER[1] / 2 + 0.25)  # the fence covers the centre line
    assert offsets.min() < -0.8 * largest and offsets.max() > 0.8 * largest

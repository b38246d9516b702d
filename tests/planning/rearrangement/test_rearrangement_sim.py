"""The Box2D rollout simulator: pushes move blocks, and are deterministic and restorable."""

import numpy as np
import pytest

from planning.rearrangement.box2d_sim import Box2DPushSim


@pytest.fixture
def row() -> tuple[Box2DPushSim, np.ndarray]:
    """Five 4 x 4 blocks in a row, 2 apart, and the 3 x 0.5 fence."""
    poses = np.array([[6.0 * i, 0.3 * (i % 2), 0.1 * i] for i in range(5)])
    sim = Box2DPushSim(np.full((5, 2), 4.0), (0.5, 3.0))
    return sim, poses


def test_state_round_trip(row):
    sim, poses = row
    sim.set_state(poses)
    assert np.allclose(sim.state(), poses, atol=1e-5)


def test_push_moves_the_block_ahead_and_only_blocks_it_reaches(row):
    sim, poses = row
    sim.set_state(poses)
    start = sim.state()
    result = sim.push(np.array([-3.0, 0.0]), np.array([1.0, 0.0]), 4.0)
    final = result.states[-1]
    assert final[0, 0] > poses[0, 0] + 2.0  # pushed
    assert final[1, 0] > poses[1, 0] + 0.5  # pushed by block 0
    assert np.array_equal(final[2:], start[2:])  # out of reach
    assert np.array_equal(result.states[0], start)
    assert np.array_equal(sim.state(), final)
    assert np.isclose(result.travels[-1], 4.0)
    assert len(result.travels) == len(result.states) == 41


def test_missing_push_changes_nothing(row):
    sim, poses = row
    sim.set_state(poses)
    start = sim.state()
    result = sim.push(np.array([-3.0, 10.0]), np.array([1.0, 0.0]), 20.0)
    assert np.array_equal(result.states[-1], start)


def test_rollouts_are_deterministic_and_history_free(row):
    sim, poses = row
    push = (np.array([-3.0, 0.5]), np.array([1.0, 0.0]), 15.0)
    sim.set_state(poses)
    first = sim.push(*push).states
    sim.push(np.array([8.0, -6.0]), np.array([0.0, 1.0]), 12.0)  # some other history
    sim.push(np.array([20.0, 1.0]), np.array([-1.0, 0.0]), 10.0)
    sim.set_state(poses)
    again = sim.push(*push).states
    fresh = Box2DPushSim(np.full((5, 2), 4.0), (0.5, 3.0))
    fresh.set_state(poses)
    assert np.array_equal(first, again)
    assert np.array_equal(first, fresh.push(*push).states)


def test_off_centre_push_turns_the_block():
    sim = Box2DPushSim(np.array([[4.0, 4.0]]), (0.5, 0.5))
    sim.set_state(np.zeros((1, 3)))
    final = sim.push(np.array([1.0, -3.0]), np.array([0.0, 1.0]), 5.0).states[-1]
    assert final[0, 2] > 0.2  # pushed right of centre going +y: turns counter-clockwise


def test_metre_scale_problems_push_the_same_way():
    unit = Box2DPushSim(np.array([[4.0, 4.0]]), (0.5, 3.0))
    metre = Box2DPushSim(np.array([[0.0254, 0.0254]]), (0.5 * 0.00635, 3 * 0.00635))
    unit.set_state(np.zeros((1, 3)))
    metre.set_state(np.zeros((1, 3)))
    a = unit.push(np.array([-3.0, 0.5]), np.array([1.0, 0.0]), 8.0).states[-1]
    b = metre.push(np.array([-3.0, 0.5]) * 0.00635, np.array([1.0, 0.0]), 8 * 0.00635).states
    assert np.allclose(b[-1][:, :2] / 0.00635, a[:, :2], atol=1e-3)

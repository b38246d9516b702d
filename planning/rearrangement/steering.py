"""Rolling out one action, with the steering function for greedy actions (eq. 3.1)."""

import dataclasses as dc

import numpy as np

from planning.rearrangement.actions import Action
from planning.rearrangement.objective import Evaluation, Objective
from planning.rearrangement.rollout import PushResult, PushSimulator
from planning.rearrangement.shapes import separations


@dc.dataclass(frozen=True)
class Step:
    """An executed action: the push as run (its distance cut where steering stopped it) and
    the state it leads to, evaluated."""

    action: Action
    state: np.ndarray  # (n, 3)
    evaluation: Evaluation


def steer(result: PushResult, objective: Objective) -> int:
    """Eq. 3.1: the index of the recorded state of T(t) with the least cost-to-goal (the
    earliest if tied; 0, the start, if the push only makes things worse)."""
    return int(np.argmin(objective.costs(result.states)))


BOUNDS_SLACK = 1e-3
"""How far (a fraction of the in-bounds area's larger side) a push may move an object further
out than it was at the push's start before the push is cut. Box2D lets touching blocks
interpenetrate by up to its linear slop, and when a state is set again those overlaps are
pushed apart, so blocks near the edge jitter by ~1e-3 block sides at the start of every push;
without a slack, a block resting on the in-bounds edge would cut every push at its first step
and freeze the search (a numerical detail the thesis leaves open, 3.6.1)."""


def valid_prefix(result: PushResult, in_bounds: np.ndarray, slack: float | None = None
                 ) -> PushResult:
    """The recorded states of `result` before the first one that moves an object's centre
    into the virtual out-of-bounds band outside `in_bounds` ([[xmin, ymin], [xmax, ymax]]):
    a push stops where it would move an object out (thesis 3.6.1). An object's excess (how far
    its centre is outside) may not grow by more than `slack` (default BOUNDS_SLACK times the
    area's larger side) over its excess at the start, so an object already outside may be
    pushed back in."""
    in_bounds = np.asarray(in_bounds, dtype=float)
    if slack is None:
        slack = BOUNDS_SLACK * float(np.max(in_bounds[1] - in_bounds[0]))
    xy = result.states[..., :2]
    excess = np.maximum(np.maximum(in_bounds[0] - xy, xy - in_bounds[1]), 0.0).max(axis=-1)
    ok = np.all(excess <= excess[0] + slack, axis=1)
    ok[0] = True
    end = len(ok) if ok.all() else int(np.argmin(ok))
    return PushResult(result.travels[:end], result.states[:end])


@dc.dataclass(frozen=True)
class Placed:
    """Objects a push may not move (closed-loop execution only, beyond the thesis): the
    push is cut before it moves one of them more than `tolerance`, as it is cut before an
    object leaves the in-bounds area (3.6.1), and (with `clearance`) before it brings an
    object it moves nearer than `clearance` to one of them, unless it was nearer already
    (then it may not come nearer still)."""

    mask: np.ndarray  # (n,) bool
    sizes: np.ndarray  # (n, 2) side lengths of every object
    tolerance: float
    clearance: float = 0.0

    @property
    def reach(self) -> np.ndarray:
        """(n,) half diagonals, at which turns are measured as arc length."""
        return np.linalg.norm(self.sizes, axis=1) / 2


def undisturbed_prefix(result: PushResult, placed: Placed) -> PushResult:
    """The recorded states of `result` before the first one that moves a placed object more
    than its tolerance from its pose at the push's start (its centre's offset, or its turn
    as arc length at its half diagonal), or, with a clearance, brings an object the push
    moved nearer to a placed one than that (Placed)."""
    states, mask = result.states, placed.mask
    offset = np.linalg.norm(states[:, :, :2] - states[:1, :, :2], axis=-1)
    arc = np.abs(states[:, :, 2] - states[:1, :, 2]) * placed.reach
    moved = np.maximum(offset, arc) > placed.tolerance
    ok = ~np.any(moved & mask, axis=1)
    movers = np.flatnonzero(moved.any(axis=0) & ~mask)
    if placed.clearance > 0 and len(movers):
        ok &= _clear(states, movers, np.flatnonzero(mask), placed)
    ok[0] = True
    end = len(ok) if ok.all() else int(np.argmin(ok))
    return PushResult(result.travels[:end], result.states[:end])


def _clear(states: np.ndarray, movers: np.ndarray, fixed: np.ndarray, placed: Placed
           ) -> np.ndarray:
    """(k,) whether no mover is nearer to a fixed object than the clearance at each state
    (or, if it started nearer, nearer than it started, less the tolerance)."""
    a = states[:, movers][:, :, None, :]  # (k, m, 1, 3)
    b = states[:, fixed][:, None, :, :]  # (k, 1, p, 3)
    gaps = separations(a, b, placed.sizes[movers][:, None, :], placed.sizes[fixed][None])
    limit = np.minimum(placed.clearance, gaps[0] - placed.tolerance)
    return np.all(gaps >= limit, axis=(1, 2))


def rollout(sim: PushSimulator, objective: Objective, poses: np.ndarray, action: Action,
            in_bounds: np.ndarray, placed: Placed | None = None) -> Step | None:
    """Runs `action` from `poses`: a greedy action up to the steering function's state, a
    random one in full, both stopped before an object leaves `in_bounds` (and before a
    `placed` object moves). None when the action changes nothing (a greedy action that
    cannot reduce the cost stops at once)."""
    sim.set_state(poses)
    result = valid_prefix(sim.push(action.start, action.direction, action.distance), in_bounds)
    if placed is not None and placed.mask.any():
        result = undisturbed_prefix(result, placed)
    k = steer(result, objective) if action.greedy else len(result.states) - 1
    if k == 0:
        return None
    state = result.states[k]
    executed = dc.replace(action, distance=float(result.travels[k]))
    return Step(executed, state, objective.evaluate(state))

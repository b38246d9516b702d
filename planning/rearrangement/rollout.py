"""The rollout simulator's interface: set a state, apply a push, read the state."""

import dataclasses as dc
from typing import Protocol

import numpy as np


@dc.dataclass(frozen=True)
class PushResult:
    """The trajectory T(t) of one push (thesis 3.4.1), sampled along the pusher's travel."""

    # Pusher travel (problem units) at each recorded state, from 0 (the start state).
    travels: np.ndarray
    # The blocks' poses at each recorded travel: (k, n, 3) array of x, y, theta.
    states: np.ndarray


class PushSimulator(Protocol):
    """What the planner needs from a rollout simulator."""

    def set_state(self, poses: np.ndarray) -> None:
        """Puts the objects at `poses` (n x 3), at rest."""

    def state(self) -> np.ndarray:
        """The objects' current poses (n x 3)."""

    def push(self, start: np.ndarray, direction: np.ndarray, distance: float) -> PushResult:
        """Moves the pusher from `start` along unit `direction` for `distance`."""

"""Age-preserving stamps. Drake's realtime pacing is approximate and never catches up, so a
measurement captured on the wall clock is stamped with its age, not its wall time:
`stamp = t_context - (wall_now - wall_capture)`."""

from __future__ import annotations

import time


def wall() -> float:
    """The clock every process of a run shares (CLOCK_MONOTONIC on Linux), seconds."""
    return time.monotonic()


def context_stamp(t_context: float, wall_capture: float, wall_now: float | None = None
                  ) -> float:
    """The context time at which something captured at `wall_capture` happened."""
    now = wall() if wall_now is None else wall_now
    return t_context - max(0.0, now - wall_capture)

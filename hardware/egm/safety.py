"""The EGM driver's safety checks, each a small pure function on numpy arrays (radians,
seconds), applied by the bridge to every joint target before it is sent:

- `finite_or_hold`: a target with a NaN or an infinity is replaced by the last one sent;
- `clamp_to_limits`: inside the model's joint limits minus a margin;
- `limit_step`: at most `v_max * dt` per joint from the last target sent, `dt` the real
  time between the two sends (capped, so that a gap in the feedback allows no jump);
- `states_ok`: motors on, EGM running, RAPID running (or undefined, as abb_libegm's
  `statesOk` in src/egm_base_interface.cpp allows, a workaround for a restart bug).

`SafetyFilter` chains them; the first target is the measured position.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np


def joint_bounds(lower: np.ndarray, upper: np.ndarray, margin: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The model's limits shrunk by `margin` on each side (rad); a joint whose range is
    narrower than two margins gets its mid-point only."""
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    lo, hi = lower + margin, upper - margin
    mid = 0.5 * (lower + upper)
    narrow = lo > hi
    return np.where(narrow, mid, lo), np.where(narrow, mid, hi)


def speed_bounds(rated: np.ndarray, fraction: float) -> np.ndarray:
    """Per-joint speed limits (rad/s): `fraction` of the rated speeds."""
    return np.abs(np.asarray(rated, float)) * float(fraction)


def is_finite(q: np.ndarray, n: int = 6) -> bool:
    """Whether `q` is `n` finite numbers."""
    q = np.asarray(q, float)
    return q.shape == (n,) and bool(np.all(np.isfinite(q)))


def finite_or_hold(q: np.ndarray, hold: np.ndarray) -> np.ndarray:
    """`q` if it is finite and of `hold`'s size, else `hold`."""
    q = np.asarray(q, float)
    return q.copy() if q.shape == np.shape(hold) and np.all(np.isfinite(q)) else np.array(hold)


def clamp_to_limits(q: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """`q` clamped into [lo, hi] joint by joint."""
    return np.minimum(np.maximum(np.asarray(q, float), lo), hi)


def limit_step(q: np.ndarray, last: np.ndarray, dt: float, v_max: np.ndarray,
               dt_cap: float) -> np.ndarray:
    """`q` moved towards from `last` by at most `v_max * min(dt, dt_cap)` per joint
    (`dt` <= 0 or not finite: no motion)."""
    if not math.isfinite(dt) or dt <= 0.0:
        return np.array(last, float)
    step = np.asarray(v_max, float) * min(dt, dt_cap)
    return np.asarray(last, float) + np.clip(np.asarray(q, float) - last, -step, step)


MOTORS_ON, MCI_RUNNING, RAPID_UNDEFINED, RAPID_RUNNING = 1, 3, 0, 2


def states_ok(motor: int, mci: int, rapid: int) -> str:
    """'' if the controller may be commanded, else what is wrong (`motors off`, ...)."""
    if motor != MOTORS_ON:
        return "motors off"
    if mci != MCI_RUNNING:
        return "EGM not running"
    if rapid not in (RAPID_RUNNING, RAPID_UNDEFINED):
        return "RAPID stopped"
    return ""


@dc.dataclass
class SafetyFilter:
    """The checks in order; `step` is called once per send with the wanted target, the
    measured position and the send time (s). Holds no clock of its own."""

    lo: np.ndarray
    hi: np.ndarray
    v_max: np.ndarray
    dt_cap: float = 0.012
    last: np.ndarray | None = None
    last_time: float = math.nan

    def first(self, measured: np.ndarray, now: float) -> np.ndarray:
        """The first target: the measured position (clamped into the limits)."""
        self.last = clamp_to_limits(measured, self.lo, self.hi)
        self.last_time = now
        return self.last.copy()

    def step(self, wanted: np.ndarray, measured: np.ndarray, now: float) -> np.ndarray:
        if self.last is None:
            return self.first(measured, now)
        q = finite_or_hold(wanted, self.last)
        q = clamp_to_limits(q, self.lo, self.hi)
        q = limit_step(q, self.last, now - self.last_time, self.v_max, self.dt_cap)
        q = clamp_to_limits(q, self.lo, self.hi)  # `last` itself is inside: a no-op
        self.last, self.last_time = q, now
        return q.copy()

"""Pushing actions and their object-centric sampling (thesis 3.3.1 and 3.4.1).

An action a = <h, v, t_v, greedy>: the pusher starts at the pre-push pose h (its centre; it is
always turned to face its motion), moves with unit velocity v for a distance (the duration times
the speed), and is evaluated greedily (steered, eq. 3.1) or not.
"""

import dataclasses as dc

import numpy as np

OVERSHOOT = 1.0
"""A greedy push ends this far (in block sides) past the point where it would carry its target
straight to the goal's projection on the push line; the steering function's state is almost
always well before (d_g stays the upper bound)."""
GAP = 0.01
"""Clearance between the pusher at its pre-push pose and the target, and between it and any
other object, in block sides (0.04 for the thesis' 4 x 4 blocks). The thesis only asks for a
collision-free pre-push pose (3.4.1); a small clearance lets the 0.5-deep pusher into the 1-wide
gaps between blocks at their goals (Character's cells are 5 apart), e.g. to nudge a block that
stopped a few tenths short of a cell next to a placed neighbour."""
MAX_BACKOFF = 3.0
"""Largest distance the pre-push pose may lie behind the nearest one, in block sides: when
another object blocks the pose next to the target, the pusher starts right behind it (and pushes
it on), and the sample is rejected if that is farther than this."""
TRIES = 20
"""Samples tried before giving up on one action."""
OFFSET_SPREAD = 0.5
"""The pusher's sideways offset from the target's centre is sampled uniformly within this
fraction of the largest offset at which its sweep still meets the target. The thesis only asks
that the push meet the object (3.4.1); with the 3-wide fence on 4-wide blocks, the central half
keeps the fence across the block's centre line, so pushes mostly translate (and a flat fence
squares the block up) instead of spinning it, while still turning it a little. Measured on
Character states where one block was stuck a few tenths short of its cell beside a neighbour,
ILS escaped in 12 of 12 runs of 6 s with it against 6 of 12 with the full range."""


@dc.dataclass(frozen=True)
class Action:
    """A straight push: from `start` (x, y) along unit `direction` for `distance`."""

    start: np.ndarray
    direction: np.ndarray
    distance: float
    greedy: bool
    target: int  # the object the action was sampled for


@dc.dataclass(frozen=True)
class Scene:
    """What action sampling needs to know about the objects and the workspace."""

    sizes: np.ndarray  # (n, 2)
    pusher_size: np.ndarray  # (2,) depth along the push, width across it
    bounds: np.ndarray  # (2, 2) the pusher's workspace [[xmin, ymin], [xmax, ymax]]
    velocity_set: str  # "com", "nesw" or "oct"
    directions: np.ndarray | None = None  # velocity_set(velocity_set), filled in if None
    offset_spread: float = OFFSET_SPREAD  # of the pusher's sideways offset (OFFSET_SPREAD)

    def __post_init__(self) -> None:
        if self.directions is None:
            object.__setattr__(self, "directions", velocity_set(self.velocity_set))


def velocity_set(name: str) -> np.ndarray | None:
    """V_NESW (4 cardinal) or V_OCT (8 principal) unit directions (thesis 3.4.1); None for
    V_com, whose directions are any unit vector through the object's centre."""
    if name == "com":
        return None
    k = {"nesw": 4, "oct": 8}[name]
    angles = 2.0 * np.pi * np.arange(k) / k
    return np.round(np.column_stack([np.cos(angles), np.sin(angles)]), 15)


def sample_direction(directions: np.ndarray | None, toward: np.ndarray | None,
                     rng: np.random.Generator) -> np.ndarray:
    """A direction from a velocity set (`velocity_set`'s array, None for V_com), from its half
    V+ = {v : v . toward >= 0} when `toward` (g - x) is given (greedy actions, thesis 3.4.1)."""
    has_goal = toward is not None and np.linalg.norm(toward) > 0
    if directions is None:
        if not has_goal:
            angle = rng.uniform(-np.pi, np.pi)
        else:
            angle = np.arctan2(toward[1], toward[0]) + rng.uniform(-np.pi / 2, np.pi / 2)
        return np.array([np.cos(angle), np.sin(angle)])
    if has_goal:
        positive = directions[directions @ toward >= -1e-12]
        directions = positive if len(positive) else directions
    return directions[rng.integers(len(directions))]


def _extents(pose: np.ndarray, size: np.ndarray, direction: np.ndarray) -> tuple[float, float]:
    """Half extents of a rectangle along `direction` and across it."""
    c, s = np.cos(pose[2]), np.sin(pose[2])
    axes = np.array([[c, s], [-s, c]]) * (size[:, None] / 2)
    across = np.array([-direction[1], direction[0]])
    return float(np.abs(axes @ direction).sum()), float(np.abs(axes @ across).sum())


def sample_action(scene: Scene, poses: np.ndarray, target: int, goal: np.ndarray,
                  greedy: bool, distance: float, rng: np.random.Generator) -> Action | None:
    """An object-centric action on `target` (thesis 3.4.1): a direction from the velocity set
    (from V+ if greedy), a collision-free pre-push pose from which the pusher's sweep meets the
    object, and a push of `distance` past the pre-push gap (a greedy push shortened to
    OVERSHOOT past the goal). None if no sample works."""
    toward = goal[:2] - poses[target, :2] if greedy else None
    for _ in range(TRIES):
        direction = sample_direction(scene.directions, toward, rng)
        length = distance
        if greedy:
            ahead = max(0.0, float(toward @ direction))
            length = min(distance, ahead + OVERSHOOT * float(scene.sizes[target].max()))
        action = _place(scene, poses, target, direction, greedy, length, rng)
        if action is not None:
            return action
    return None


def _place(scene: Scene, poses: np.ndarray, target: int, direction: np.ndarray, greedy: bool,
           distance: float, rng: np.random.Generator) -> Action | None:
    size = scene.sizes[target]
    along, across = _extents(poses[target], size, direction)
    depth, width = scene.pusher_size
    reach = across + width / 2 - GAP * size.max()
    spread = scene.offset_spread
    offset = 0.0 if scene.velocity_set == "com" else spread * rng.uniform(-reach, reach)
    normal = np.array([-direction[1], direction[0]])
    base = poses[target, :2] + offset * normal
    nearest = along + depth / 2 + GAP * size.max()
    back = free_backoff(base, direction, np.array([depth, width]), poses, scene.sizes, target,
                        nearest, GAP * size.max())
    if back > nearest + MAX_BACKOFF * size.max():
        return None
    start = base - back * direction
    travel = _clip_travel(start, direction, back - along - depth / 2 + distance, scene.bounds)
    if not _inside(start, scene.bounds) or travel <= 0:
        return None
    return Action(start, direction, travel, greedy, target)


def blocking_intervals(base: np.ndarray, direction: np.ndarray, pusher: np.ndarray,
                       poses: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """(m, 2) open intervals (lo, hi) of the back-off b for which the pusher (depth, width),
    centred at base - b * direction and facing `direction`, overlaps each rectangle; empty
    intervals have lo >= hi. Exact, by the separating axis theorem: the pusher's projection on
    each of the four candidate axes moves linearly with b, so each axis gives an interval and
    the rectangles overlap on the intersection of the four."""
    poses, sizes = np.atleast_2d(poses), np.atleast_2d(sizes)
    normal = np.array([-direction[1], direction[0]])
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    u, w = np.column_stack([c, s]), np.column_stack([-s, c])  # (m, 2) block axes
    axes = np.stack([np.broadcast_to(direction, u.shape), np.broadcast_to(normal, u.shape), u, w],
                    axis=1)  # (m, 4, 2)
    rp = (pusher[0] / 2 * np.abs(axes @ direction) + pusher[1] / 2 * np.abs(axes @ normal))
    rb = (sizes[:, :1] / 2 * np.abs(np.einsum("mkj,mj->mk", axes, u))
          + sizes[:, 1:] / 2 * np.abs(np.einsum("mkj,mj->mk", axes, w)))
    gap = np.einsum("mkj,mj->mk", axes, base - poses[:, :2])  # (base - c_j) . a
    rate = axes @ direction  # d(c_p . a) / db = -(d . a)
    radius = rp + rb
    moving = np.abs(rate) > 1e-12
    safe = np.where(moving, rate, 1.0)
    e1, e2 = (gap - radius) / safe, (gap + radius) / safe
    lo = np.where(moving, np.minimum(e1, e2), np.where(np.abs(gap) < radius, -np.inf, np.inf))
    hi = np.where(moving, np.maximum(e1, e2), np.where(np.abs(gap) < radius, np.inf, -np.inf))
    return np.column_stack([lo.max(axis=1), hi.min(axis=1)])


def free_backoff(base: np.ndarray, direction: np.ndarray, pusher: np.ndarray,
                 poses: np.ndarray, sizes: np.ndarray, target: int, nearest: float,
                 clearance: float) -> float:
    """The least back-off b >= `nearest` at which the pusher at base - b * direction is at
    least `clearance` (along the push line) clear of every object but `target`."""
    others = np.arange(len(poses)) != target
    intervals = blocking_intervals(base, direction, pusher, poses[others], sizes[others])
    intervals = intervals[(intervals[:, 0] < intervals[:, 1]) & (intervals[:, 1] > nearest)]
    back = nearest
    for lo, hi in intervals[np.argsort(intervals[:, 0])]:
        if lo - clearance > back:
            break
        back = max(back, hi + clearance)
    return float(back)


def _inside(point: np.ndarray, bounds: np.ndarray) -> bool:
    return bool(np.all(point >= bounds[0]) and np.all(point <= bounds[1]))


def _clip_travel(start: np.ndarray, direction: np.ndarray, travel: float, bounds: np.ndarray
                 ) -> float:
    """`travel`, shortened so that the pusher's centre stays inside `bounds`."""
    for axis in range(2):
        d = direction[axis]
        if abs(d) > 1e-12:
            limit = (bounds[1, axis] if d > 0 else bounds[0, axis]) - start[axis]
            travel = min(travel, limit / d)
    return float(travel)

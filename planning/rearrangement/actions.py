"""Pushing actions and their object-centric sampling (thesis 3.3.1 and 3.4.1).

An action a = <h, v, t_v, greedy>: the pusher starts at the pre-push pose h (its centre; it is
always turned to face its motion), moves with unit velocity v for a distance (the duration times
the speed), and is evaluated greedily (steered, eq. 3.1) or not.
"""

import dataclasses as dc

import numpy as np

from planning.rearrangement.shapes import overlaps

OVERSHOOT = 1.0
"""A greedy push ends this far (in block sides) past the point where it would carry its target
straight to the goal's projection on the push line; the steering function's state is almost
always well before (d_g stays the upper bound)."""
GAP = 0.02
"""Clearance between pusher and target at the nearest pre-push pose, in block sides."""
BACKOFF = 0.25
"""Step by which a colliding pre-push pose is moved back, in block sides."""
MAX_BACKOFF = 3.0
"""Largest total back-off before the sample is rejected, in block sides."""
TRIES = 20
"""Samples tried before giving up on one action."""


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
    offset = 0.0 if scene.velocity_set == "com" else rng.uniform(-reach, reach)
    normal = np.array([-direction[1], direction[0]])
    base = poses[target, :2] + offset * normal
    angle = np.arctan2(direction[1], direction[0])
    pusher = np.array([depth, width])
    back = along + depth / 2 + GAP * size.max()
    step = BACKOFF * size.max()
    while back <= along + depth / 2 + MAX_BACKOFF * size.max():
        start = base - back * direction
        pose = np.array([start[0], start[1], angle])
        if not np.any(overlaps(pose, pusher, poses, scene.sizes)):
            travel = _clip_travel(start, direction, back - along - depth / 2 + distance,
                                  scene.bounds)
            if not _inside(start, scene.bounds) or travel <= 0:
                return None
            return Action(start, direction, travel, greedy, target)
        back += step
    return None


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

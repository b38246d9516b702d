"""2D planning problem files (`scenarios/primitives2d/<name>.yaml`, thesis sections
5.6.3-5.6.5), loaded into a `planning.primitives.scenes2d.Problem2D`.

A file names the plane (`kind`: top-down pushing on a limit surface, or vertical with
gravity), the object, the walls (rectangles [cx, cy, w, h, theta]; the ground is one, in the
vertical plane) or a seeded `maze`, start, goal and tolerance, friction, the fingers (how many,
on which sides), the sampling box and the RRT's parameters. Every value is checked; a bad file
raises `Problem2DError`, one line `file:line: field: expected ..., got ...` (exit code 2).
"""


import dataclasses as dc
import math
from pathlib import Path

import numpy as np

from planning.primitives.collision2d import Rect
from planning.primitives.scenes2d import Problem2D, RrtParams, maze_problem
from planning.value_checks import (
    COUNT,
    FRACTION,
    NON_NEGATIVE,
    POSITIVE,
    POSITIVE_OR_INF,
    SEED,
    Check,
    each,
    one_of,
    vector,
)
from systems.errors import ScenarioError
from systems.paths import SCENARIOS_DIR
from systems.scenario_files import FieldLocator
from systems.yaml_schema import load_checked, read_checked

PROBLEMS_DIR = SCENARIOS_DIR / "primitives2d"
NAMES = ("maze", "narrow-passage", "lift-and-flip")
SIDES = ("bottom", "right", "top", "left")  # collision2d.boundary_point sides 0..3


class Problem2DError(ScenarioError):
    """A 2D problem file is malformed: one line naming the file, the line and the field."""


@dc.dataclass
class RrtConfig:
    """Algorithm 10's parameters (see `planning.primitives.scenes2d.RrtParams`)."""

    # Probability of extending toward the goal instead of a uniform sample.
    goal_bias: float = 0.5
    # Rollout step, weighted SE(2) length.
    step: float = 0.2
    # Longest rollout, weighted SE(2) length.
    max_distance: float = 2.0
    # w_theta of the distance dx^2 + dy^2 + w_theta dtheta^2.
    angle_weight: float = 0.5
    # New finger placements tried per extension.
    hand_samples: int = 3
    # Probability of keeping the fingers already in contact.
    keep_fingers: float = 0.8
    # Best primitives rolled out per finger placement.
    primitives_per_hand: int = 2
    # Largest rotation per rollout step, rad.
    max_angle_step: float = 0.1
    # Largest penetration of the object into a wall on any path pose.
    penetration: float = 0.01

    __checks__ = {"goal_bias": FRACTION, "step": POSITIVE, "max_distance": POSITIVE,
                  "angle_weight": NON_NEGATIVE, "hand_samples": COUNT,
                  "keep_fingers": FRACTION, "primitives_per_hand": COUNT,
                  "max_angle_step": POSITIVE, "penetration": NON_NEGATIVE}


@dc.dataclass
class Problem2DFile:
    """One 2D planning problem."""

    # The problem's name (JSON, run folders); the file's stem when empty.
    name: str = ""
    # 'top-down' (pushing on the limit surface, Problem 5.4) or 'vertical' (gravity along -y).
    kind: str = "top-down"
    # Object rectangle size [w, h] along its own axes.
    size: list[float] = dc.field(default_factory=lambda: [1.0, 1.0])
    # Object mass, kg (vertical only).
    mass: float = 1.0
    # Gravity, m/s^2 (vertical only).
    gravity: float = 9.81
    # Diagonal of the limit surface A (top-down only): A^-1 v = sum b lambda.
    limit_surface: list[float] = dc.field(default_factory=lambda: [1.0, 1.0, 0.2])
    # Friction finger/object and wall (or ground)/object.
    finger_friction: float = 0.8
    environment_friction: float = 0.3
    # Largest normal force of each finger, N (.inf: none).
    force_max: float = math.inf
    # Number of point fingers and the object's sides they may touch.
    fingers: int = 1
    finger_sides: list[str] = dc.field(default_factory=lambda: list(SIDES))
    # Walls [cx, cy, w, h, theta]; with `maze` the generator's walls are used instead.
    walls: list[list[float]] = dc.field(default_factory=list)
    # [rows, cols] of a random maze drawn from the seed (empty: no maze).
    maze: list[int] = dc.field(default_factory=list)
    # Start and goal poses [x, y, theta] (a maze gives its own).
    start: list[float] = dc.field(default_factory=list)
    goal: list[float] = dc.field(default_factory=list)
    # Goal tolerance [position, angle]; an angle >= pi accepts any orientation.
    goal_tolerance: list[float] = dc.field(default_factory=lambda: [0.2, 0.1])
    # Sampling box [xmin, xmax, ymin, ymax] (a maze gives its own when empty).
    bounds: list[float] = dc.field(default_factory=list)
    # Default seed (maze and RRT) and planning time limit, s; the CLI overrides both.
    seed: int = 0
    time_limit: float = 60.0
    rrt: RrtConfig = dc.field(default_factory=RrtConfig)

    __checks__ = {"kind": one_of("top-down", "vertical"), "size": vector(2, item=POSITIVE),
                  "mass": POSITIVE, "gravity": POSITIVE,
                  "limit_surface": vector(3, item=POSITIVE),
                  "finger_friction": NON_NEGATIVE, "environment_friction": NON_NEGATIVE,
                  "force_max": POSITIVE_OR_INF, "fingers": COUNT,
                  "finger_sides": Check("a list of sides " + ", ".join(SIDES),
                                        choices=SIDES),
                  "walls": each(vector(5)), "maze": vector(0, 2, item=COUNT),
                  "start": vector(0, 3), "goal": vector(0, 3),
                  "goal_tolerance": vector(2, item=POSITIVE),
                  "bounds": vector(0, 4), "seed": SEED, "time_limit": POSITIVE}


def resolve_problem_path(name: str) -> Path:
    """A path as given, else `scenarios/primitives2d/<name>[.yaml]`."""
    for candidate in (Path(name), PROBLEMS_DIR / name, PROBLEMS_DIR / f"{name}.yaml"):
        if candidate.is_file():
            return candidate
    raise Problem2DError(f"{name}: no such problem (expected one of {', '.join(NAMES)} or a "
                         "file)")


def load_problem(path: str | Path, seed: int | None = None,
                 time_limit: float | None = None) -> Problem2D:
    """Reads and checks a problem file; ``seed`` and ``time_limit`` override the file's."""
    path = Path(path)
    node = read_checked(path, Problem2DFile, Problem2DError, "problem file")
    f = load_checked(path, node, Problem2DFile, Problem2DError)
    where = FieldLocator.of(path, node)

    def fail(field: str, message: str):
        return Problem2DError(str(where.error(field, message)))

    for i, w in enumerate(f.walls):
        if w[2] <= 0 or w[3] <= 0:
            raise fail(f"walls[{i}]", f"expected a positive size w, h, got {w[2]}, {w[3]}")
    if f.bounds and not (f.bounds[0] < f.bounds[1] and f.bounds[2] < f.bounds[3]):
        raise fail("bounds", f"expected xmin < xmax and ymin < ymax, got {f.bounds}")
    if not f.maze:
        for field in ("start", "goal", "bounds"):
            if not getattr(f, field):
                raise fail(field, "expected a value (only a maze problem gives its own)")
    if not f.finger_sides:
        raise fail("finger_sides", "expected at least one side")
    seed = f.seed if seed is None else int(seed)
    rrt = RrtParams(**dc.asdict(f.rrt))
    common = dict(name=f.name or path.stem, kind=f.kind, size=tuple(f.size),
                  finger_mu=f.finger_friction, env_mu=f.environment_friction,
                  fingers=f.fingers, finger_sides=tuple(SIDES.index(s) for s in f.finger_sides),
                  force_max=f.force_max, limit_surface=tuple(f.limit_surface), mass=f.mass,
                  gravity=f.gravity, rrt=rrt, seed=seed, goal_tolerance=tuple(f.goal_tolerance),
                  time_limit=f.time_limit if time_limit is None else float(time_limit))
    if f.maze:
        common.pop("seed")
        problem = maze_problem(seed, tuple(f.maze), **common)
        extra = {}
        if f.start:
            extra["start"] = np.array(f.start, float)
        if f.goal:
            extra["goal"] = np.array(f.goal, float)
        if f.bounds:
            extra["bounds"] = tuple(f.bounds)
        return problem.with_(**extra) if extra else problem
    walls = tuple(Rect(*map(float, w)) for w in f.walls)
    return Problem2D(walls=walls, start=np.array(f.start, float), goal=np.array(f.goal, float),
                     bounds=tuple(f.bounds), **common)

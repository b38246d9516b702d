"""The 2D planning problems of thesis sections 5.6.3-5.6.5 as plain data: the object, the
walls (the ground too, in the vertical plane), start, goal, friction, force limits, where the
fingers may touch, and the RRT's parameters. `systems.primitives.problem2d_files` reads them
from YAML; the defaults here are the values the files state and explain.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from planning.primitives.collision2d import Rect
from planning.primitives.maze import CELL, generate_maze


@dataclass(frozen=True)
class RrtParams:
    """Algorithm 10's parameters (the thesis states none; see the problem files)."""

    goal_bias: float = 0.5  # probability of extending toward the goal
    step: float = 0.2  # rollout step, weighted SE(2) length (DMP2D rrt_kinodynamic.py L702)
    max_distance: float = 2.0  # a rollout stops after this weighted length
    angle_weight: float = 0.5  # w_theta of the distance dx^2 + dy^2 + w_theta dtheta^2
    hand_samples: int = 3  # finger placements tried per extension (besides the kept ones)
    keep_fingers: float = 0.8  # probability of keeping the fingers in contact (DMP2D: 4/5)
    primitives_per_hand: int = 2  # best primitives rolled out per finger placement
    max_angle_step: float = 0.1  # rad per rollout step
    penetration: float = 0.01  # largest allowed penetration of the object into a wall
    finger_clearance: float = 1e-3  # a finger may be this far inside a wall (touching)
    corner_margin: float = 0.05  # fingers stay this far (fraction of the side) from corners
    no_progress: float = 1e-3  # |v*| below this (and no distance gained): the rollout ends


@dataclass(frozen=True)
class Problem2D:
    """One planar planning problem."""

    name: str
    kind: str  # 'top-down' | 'vertical'
    size: tuple[float, float]  # object (w, h)
    walls: tuple[Rect, ...]
    start: np.ndarray  # (x, y, theta)
    goal: np.ndarray
    goal_tolerance: tuple[float, float]  # (position, angle); angle >= pi: any angle
    finger_mu: float
    env_mu: float
    fingers: int
    finger_sides: tuple[int, ...]  # collision2d.boundary_point sides the fingers may use
    bounds: tuple[float, float, float, float]  # sampling box xmin, xmax, ymin, ymax
    force_max: float = np.inf
    limit_surface: tuple[float, float, float] = (1.0, 1.0, 0.2)
    mass: float = 1.0
    gravity: float = 9.81
    rrt: RrtParams = field(default_factory=RrtParams)
    seed: int = 0
    time_limit: float = 60.0

    @property
    def angle_free(self) -> bool:
        return self.goal_tolerance[1] >= np.pi

    def with_(self, **kw) -> Problem2D:
        return replace(self, **kw)


def maze_problem(seed: int, shape=(3, 3), **kw) -> Problem2D:
    """The Maze problem of ``seed``: a 1 x 1 block from cell (0, 0) to the farthest cell;
    ``kw`` overrides the other fields."""
    maze = generate_maze(seed, tuple(shape))
    start = np.array([*maze.centre(maze.start), 0.0])
    goal = np.array([*maze.centre(maze.goal), 0.0])
    lo = -CELL / 2
    defaults = dict(name="maze", kind="top-down", size=(1.0, 1.0), walls=maze.walls,
                    start=start, goal=goal, goal_tolerance=(0.2, np.pi), finger_mu=0.8,
                    env_mu=0.3, fingers=1, finger_sides=(0, 1, 2, 3),
                    bounds=(lo, CELL * (shape[0] - 1) + CELL / 2, lo,
                            CELL * (shape[1] - 1) + CELL / 2),
                    rrt=RrtParams(angle_weight=0.1), seed=seed)
    defaults.update(kw)
    return Problem2D(**defaults)


def goal_reached(problem: Problem2D, pose) -> bool:
    pos_err, ang_err = pose_error(problem, pose)
    return pos_err <= problem.goal_tolerance[0] and (
        problem.angle_free or ang_err <= problem.goal_tolerance[1])


def wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def pose_error(problem: Problem2D, pose) -> tuple[float, float]:
    """(position, |angle|) error of a pose from the goal."""
    d = np.asarray(pose, float) - problem.goal
    return float(np.hypot(d[0], d[1])), float(abs(wrap(d[2])))

"""A problem made concrete: numbered objects, their initial poses and the objective."""

import dataclasses as dc

import numpy as np

from planning.rearrangement.objective import Objective, Term
from planning.rearrangement.packing import grid_packing, random_packing
from planning.rearrangement.problem import GoalTerm, PlannerParams, Problem


@dc.dataclass(frozen=True)
class Instance:
    """One trial of a problem, as arrays (object i is the i-th block in file order)."""

    name: str
    sizes: np.ndarray  # (n, 2) block side lengths
    symmetry: np.ndarray  # (n,) radial symmetries
    classes: tuple[str, ...]  # (n,) class names
    colors: tuple[str, ...]  # (n,) display colours
    initial: np.ndarray  # (n, 3) initial poses
    objective: Objective
    bounds: np.ndarray  # (2, 2) [[xmin, ymin], [xmax, ymax]] of the pusher's workspace
    in_bounds: np.ndarray  # (2, 2) the same inside the out-of-bounds band
    pusher_size: np.ndarray  # (2,) depth along the push, width across it
    params: PlannerParams

    @property
    def num_objects(self) -> int:
        """Number of objects n."""
        return len(self.sizes)


def make_instance(problem: Problem, trial: int = 0) -> Instance:
    """The objects, initial state (seed `problem.initial.seed + trial`) and objective."""
    groups = problem.objects
    sizes = np.array([g.size for g in groups for _ in range(g.count)], dtype=float)
    symmetry = np.array([g.symmetry for g in groups for _ in range(g.count)])
    classes = tuple(g.name for g in groups for _ in range(g.count))
    colors = tuple(g.color for g in groups for _ in range(g.count))
    ws = problem.workspace
    center, size = np.array(ws.center, float), np.array(ws.size, float)
    bounds = np.array([center - size / 2, center + size / 2])
    inner = size - 2 * ws.margin
    initial = _initial_poses(problem, sizes, center, inner, trial)
    objective = Objective(_terms(problem.goals, classes, initial), symmetry)
    return Instance(problem.name, sizes, symmetry, classes, colors, initial, objective, bounds,
                    np.array([center - inner / 2, center + inner / 2]),
                    np.array(problem.pusher.size, float), problem.planner)


def _initial_poses(problem: Problem, sizes: np.ndarray, center: np.ndarray, inner: np.ndarray,
                   trial: int) -> np.ndarray:
    explicit = [np.array(g.poses, float) if g.poses else np.full((g.count, 3), np.nan)
                for g in problem.objects]
    poses = np.concatenate(explicit)
    free = np.isnan(poses[:, 0])
    if not np.any(free):
        return poses
    init = problem.initial
    rng = np.random.default_rng(init.seed + trial)
    if init.kind == "grid":
        poses[free] = grid_packing(int(free.sum()), init.columns, init.pitch, center, rng)
    else:
        poses[free] = _random_around(sizes, poses, free, center, inner, rng,
                                     init.random_orientation)
    return poses


def _random_around(sizes: np.ndarray, poses: np.ndarray, free: np.ndarray, center: np.ndarray,
                   inner: np.ndarray, rng: np.random.Generator, random_orientation: bool
                   ) -> np.ndarray:
    if np.all(free):
        return random_packing(sizes, center, inner, rng, random_orientation)
    raise ValueError("mixing explicit and random initial poses is not supported")


def _terms(goals: list[GoalTerm], classes: tuple[str, ...], initial: np.ndarray
           ) -> tuple[Term, ...]:
    taken = np.zeros(len(classes), dtype=bool)
    terms = []
    for g in goals:
        candidates = np.array([i for i, c in enumerate(classes)
                               if c == g.object_class and not taken[i]], dtype=int)
        if g.nearest_to:
            d = np.linalg.norm(initial[candidates, :2] - np.array(g.nearest_to), axis=1)
            candidates = candidates[np.argsort(d, kind="stable")]
        chosen = np.sort(candidates[: g.count or len(candidates)])
        taken[chosen] = True
        goal_poses = np.array(g.goals, dtype=float)
        goal_poses = np.tile(goal_poses, (len(chosen) // len(goal_poses), 1))
        terms.append(Term(g.kind, chosen, goal_poses, np.array(g.weights, float), g.tolerance))
    return tuple(terms)

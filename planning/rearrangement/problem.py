"""Rearrangement problem files (scenarios/rearrangement/*.yaml) as typed dataclasses.

Lengths are in the problem's own unit (the thesis' simulated problems use its abstract units,
the physical ones metres); angles in radians. Drake's `yaml_load_typed` needs real type
objects, so this module must not use `from __future__ import annotations`.
"""

import dataclasses as dc

from planning.value_checks import (
    COUNT,
    FRACTION,
    NON_NEGATIVE,
    NON_NEGATIVE_INT,
    POSITIVE,
    SEED,
    each,
    one_of,
    vector,
)


@dc.dataclass
class Workspace:
    """The rectangle the pusher works in (thesis 3.6.1: a 40 x 40 square)."""

    # Centre (x, y) of the workspace.
    center: list[float] = dc.field(default_factory=lambda: [0.0, 0.0])
    # Width and height of the workspace, out-of-bounds band included.
    size: list[float] = dc.field(default_factory=lambda: [40.0, 40.0])
    # Thickness of the virtual out-of-bounds band inside the workspace's edge (thesis 3.6.1):
    # only the pusher goes there; objects start inside it and goals lie inside it.
    margin: float = 2.0

    __checks__ = {"center": vector(2), "size": vector(2, item=POSITIVE), "margin": NON_NEGATIVE}


@dc.dataclass
class ObjectGroup:
    """A class of identical rectangular blocks."""

    # Class name; goal terms select objects by it, and assignment terms permute within it.
    name: str = ""
    # Display colour (a matplotlib colour name).
    color: str = "gray"
    # Side lengths (x, y) of the block.
    size: list[float] = dc.field(default_factory=lambda: [4.0, 4.0])
    # Number of radial symmetries m of the block (thesis 3.5.1): 4 for a square.
    symmetry: int = 4
    # Number of blocks in this class.
    count: int = 1
    # Initial poses [x, y, theta], one per block; empty: the blocks are placed by `initial`.
    poses: list[list[float]] = dc.field(default_factory=list)

    __checks__ = {"size": vector(2, item=POSITIVE), "symmetry": COUNT, "count": COUNT,
                  "poses": each(vector(3))}


@dc.dataclass
class InitialState:
    """How blocks without explicit poses are placed."""

    # "random": uniform, non-overlapping poses inside the out-of-bounds band; "grid": a packed
    # grid of cells centred in the workspace, the blocks shuffled over the cells.
    kind: str = "random"
    # Seed of the placement; trial k of a benchmark uses seed + k.
    seed: int = 0
    # random: uniformly random orientations if true, axis-aligned blocks if false.
    random_orientation: bool = True
    # grid: number of columns (the rows follow from the number of blocks).
    columns: int = 1
    # grid: centre-to-centre spacing of the cells (at least the blocks' size).
    pitch: float = 4.0

    __checks__ = {"kind": one_of("random", "grid"), "seed": SEED, "columns": COUNT,
                  "pitch": POSITIVE}


@dc.dataclass
class Pusher:
    """The pusher, a rectangle that moves in straight lines without turning (thesis 3.3.1)."""

    # [depth along the push, width across it]: the 3 x 0.5 fence is [0.5, 3.0].
    size: list[float] = dc.field(default_factory=lambda: [0.5, 3.0])

    __checks__ = {"size": vector(2, item=POSITIVE)}


@dc.dataclass
class GoalTerm:
    """One term of the cost-to-goal (thesis 3.5): which objects go where, and how close."""

    # "euclidean": weighted Euclidean distance (eq. 3.2) of each object to its own goal or
    # to one shared goal; "assignment": linear assignment distance (eqs. 3.3-3.4) of identical
    # objects to a set of goals.
    kind: str = "euclidean"
    # Class (ObjectGroup.name) of the objects of this term; objects taken by an earlier term
    # are skipped.
    object_class: str = ""
    # Number of objects of the class this term takes; 0 for all that remain.
    count: int = 0
    # If given (x, y), the term takes the `count` remaining objects nearest to this point in
    # the initial state (Singulate's target block); otherwise the first ones.
    nearest_to: list[float] = dc.field(default_factory=list)
    # Goal poses [x, y, theta]. euclidean: one shared by all its objects, or one per object;
    # assignment: as many as objects, or a list repeated to that number.
    goals: list[list[float]] = dc.field(default_factory=list)
    # Weights of x, y and theta in the weighted norm (3.5.1); an angle weight is a length.
    weights: list[float] = dc.field(default_factory=lambda: [1.0, 1.0, 0.0])
    # Goal tolerance delta: an object is at its goal when its distance is at most this.
    tolerance: float = 0.1

    __checks__ = {"kind": one_of("euclidean", "assignment"), "count": NON_NEGATIVE_INT,
                  "nearest_to": vector(0, 2), "goals": each(vector(3)),
                  "weights": vector(3, item=NON_NEGATIVE), "tolerance": POSITIVE}


@dc.dataclass
class PlannerParams:
    """Parameters of the planner (thesis 3.4 and 3.6.2)."""

    # Default method when none is asked for: "ils" (Algorithm 2) or "egreedy".
    method: str = "ils"
    # Pusher velocity set: "com" (V_com), "nesw" (V_NESW) or "oct" (V_OCT) (thesis 3.4.1).
    velocity_set: str = "nesw"
    # Maximum greedy push distance d_g (thesis 3.3.1).
    greedy_distance: float = 20.0
    # Push distance of a random (non-greedy) action, d_r (thesis 3.3.1).
    random_distance: float = 8.0
    # epsilon-greedy rollouts: probability of a greedy action. The thesis' epsilon of
    # section 3.6.2 (0.85, 0.999, ...) is used this way; see planning/rearrangement/search.py.
    greedy_probability: float = 0.85
    # ILS: initial temperature rho_0 of the annealing schedule (Algorithm 3, lines 5-6).
    temperature: float = 1.7
    # ILS: actions per local search, N_search of Algorithm 3 (not given in the thesis).
    # 10: by then the annealed epsilon is ~0.003 (rho_0 = 1.7); 5 and 30 escaped Character's
    # stuck states no better in our tests.
    search_length: int = 10
    # Planning time limit in seconds (thesis 3.6.2).
    time_limit: float = 20.0
    # epsilon-greedy: after this many samples in a row that change nothing, the next action
    # is a random one (0: never; see STUCK_SAMPLES in planning/rearrangement/search.py).
    stuck_samples: int = 0

    __checks__ = {"method": one_of("ils", "egreedy"), "velocity_set": one_of("com", "nesw", "oct"),
                  "greedy_distance": POSITIVE, "random_distance": POSITIVE,
                  "greedy_probability": FRACTION, "temperature": POSITIVE, "search_length": COUNT,
                  "time_limit": POSITIVE, "stuck_samples": NON_NEGATIVE_INT}


@dc.dataclass
class Problem:
    """A non-prehensile rearrangement problem (thesis 3.3.1 and 3.6)."""

    # Name of the problem, e.g. "sorting-24"; the file's stem if empty.
    name: str = ""
    # One line saying what the problem is and where its numbers come from.
    description: str = ""
    # The workspace and its out-of-bounds band.
    workspace: Workspace = dc.field(default_factory=Workspace)
    # The blocks, by class; objects are numbered in this order.
    objects: list[ObjectGroup] = dc.field(default_factory=list)
    # Placement of the blocks that have no explicit poses.
    initial: InitialState = dc.field(default_factory=InitialState)
    # The pusher's shape.
    pusher: Pusher = dc.field(default_factory=Pusher)
    # The goal terms; every object must be covered by exactly one.
    goals: list[GoalTerm] = dc.field(default_factory=list)
    # The planner's parameters.
    planner: PlannerParams = dc.field(default_factory=PlannerParams)

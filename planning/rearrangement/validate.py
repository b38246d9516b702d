"""Checks of a problem's values beyond their types; each failure is one ValueError line
"field: expected ..., got ..."."""

import numpy as np

from planning.rearrangement.packing import MAX_PACKING_FACTOR, packing_factor
from planning.rearrangement.problem import GoalTerm, ObjectGroup, PlannerParams, Problem
from planning.rearrangement.shapes import overlaps

VELOCITY_SETS = ("com", "nesw", "oct")
METHODS = ("ils", "egreedy")
INITIAL_KINDS = ("random", "grid")
TERM_KINDS = ("euclidean", "assignment")


def _require(ok: bool, field: str, expected: str, got: object) -> None:
    if not ok:
        raise ValueError(f"{field}: expected {expected}, got {got!r}")


def _vector(values: list[float], length: int, field: str, positive: bool = False) -> None:
    _require(len(values) == length, field, f"a list of {length} numbers", values)
    if positive:
        _require(all(v > 0 for v in values), field, "positive numbers", values)


def validate_problem(problem: Problem) -> None:
    """Raises ValueError naming the first invalid field of `problem`."""
    ws = problem.workspace
    _vector(ws.center, 2, "workspace.center")
    _vector(ws.size, 2, "workspace.size", positive=True)
    _require(0 <= ws.margin < min(ws.size) / 2, "workspace.margin",
             "a number in [0, half the workspace's smaller side)", ws.margin)
    _require(len(problem.objects) > 0, "objects", "at least one object class", [])
    names = [g.name for g in problem.objects]
    for i, group in enumerate(problem.objects):
        _validate_group(group, f"objects[{i}]")
        _require(names.count(group.name) == 1, f"objects[{i}].name", "a unique name", group.name)
    init = problem.initial
    _require(init.kind in INITIAL_KINDS, "initial.kind", " or ".join(INITIAL_KINDS), init.kind)
    _require(init.columns >= 1, "initial.columns", "at least 1", init.columns)
    largest = max(max(g.size) for g in problem.objects)
    _require(init.kind != "grid" or init.pitch >= largest, "initial.pitch",
             f"at least the largest block side {largest}", init.pitch)
    _vector(problem.pusher.size, 2, "pusher.size", positive=True)
    _validate_goals(problem)
    _validate_planner(problem.planner)
    _validate_placement(problem)


def _in_bounds(problem: Problem) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) corners of the in-bounds area (inside the out-of-bounds band)."""
    ws = problem.workspace
    half = np.array(ws.size, float) / 2 - ws.margin
    return np.array(ws.center, float) - half, np.array(ws.center, float) + half


def _inside(point: list[float], box: tuple[np.ndarray, np.ndarray]) -> bool:
    return bool(np.all(box[0] <= point[:2]) and np.all(np.asarray(point[:2]) <= box[1]))


def _validate_placement(problem: Problem) -> None:
    """Blocks and goals inside the in-bounds area, explicit poses not overlapping, and an
    initial state that can be made (a packing within reach, a grid that fits)."""
    box = _in_bounds(problem)
    area = box[1] - box[0]
    where = f"the in-bounds area [{box[0][0]:g}, {box[1][0]:g}] x [{box[0][1]:g}, {box[1][1]:g}]"
    for i, group in enumerate(problem.objects):
        _require(group.size[0] <= area[0] and group.size[1] <= area[1], f"objects[{i}].size",
                 f"a block that fits in {where}", group.size)
    for i, term in enumerate(problem.goals):
        for j, goal in enumerate(term.goals):
            _require(_inside(goal, box), f"goals[{i}].goals[{j}]", f"a goal inside {where}", goal)
        if term.nearest_to:
            _require(_inside(term.nearest_to, box), f"goals[{i}].nearest_to",
                     f"a point inside {where}", term.nearest_to)
    explicit = [bool(g.poses) for g in problem.objects]
    if any(explicit) and not all(explicit):
        i = explicit.index(False)
        _require(False, f"objects[{i}].poses", "poses for every class or for none (mixing "
                 "explicit and sampled initial poses is not supported)", [])
    if all(explicit):
        _validate_poses(problem, box, where)
        return
    sizes = np.array([g.size for g in problem.objects for _ in range(g.count)], float)
    if problem.initial.kind == "random":
        factor = packing_factor(sizes, area)
        _require(factor <= MAX_PACKING_FACTOR, "objects", f"blocks covering at most "
                 f"{MAX_PACKING_FACTOR:.0%} of {where} (a random packing)",
                 f"packing factor {factor:.2f}")
    else:
        init, largest = problem.initial, float(np.max(sizes))
        columns = min(init.columns, len(sizes))
        rows = -(-len(sizes) // init.columns)
        extent = np.array([columns - 1, rows - 1]) * init.pitch + largest
        _require(bool(np.all(extent <= area)), "initial.columns",
                 f"a grid that fits in {where}", f"{columns} x {rows} cells at pitch "
                 f"{init.pitch:g}")


def _validate_poses(problem: Problem, box: tuple[np.ndarray, np.ndarray], where: str) -> None:
    placed, sizes, names = [], [], []
    for i, group in enumerate(problem.objects):
        for j, pose in enumerate(group.poses):
            field = f"objects[{i}].poses[{j}]"
            _require(_inside(pose, box), field, f"a block inside {where}", pose)
            if placed:
                hit = overlaps(np.array(pose, float), np.array(group.size, float),
                               np.array(placed), np.array(sizes))
                _require(not np.any(hit), field, "a block not overlapping the others",
                         f"{pose}, which overlaps {names[int(np.argmax(hit))]}")
            placed.append(pose)
            sizes.append(group.size)
            names.append(field)


def _validate_group(group: ObjectGroup, field: str) -> None:
    _require(bool(group.name), f"{field}.name", "a non-empty class name", group.name)
    _vector(group.size, 2, f"{field}.size", positive=True)
    _require(group.symmetry >= 1, f"{field}.symmetry", "an integer >= 1", group.symmetry)
    _require(group.count >= 1, f"{field}.count", "an integer >= 1", group.count)
    _require(len(group.poses) in (0, group.count), f"{field}.poses",
             f"none or {group.count} poses", len(group.poses))
    for j, pose in enumerate(group.poses):
        _vector(pose, 3, f"{field}.poses[{j}]")


def _validate_goals(problem: Problem) -> None:
    _require(len(problem.goals) > 0, "goals", "at least one goal term", [])
    remaining = {g.name: g.count for g in problem.objects}
    for i, term in enumerate(problem.goals):
        taken = _validate_term(term, f"goals[{i}]", remaining)
        remaining[term.object_class] -= taken
    left = {name: n for name, n in remaining.items() if n}
    _require(not left, "goals", "terms covering every object", f"uncovered: {left}")


def _validate_term(term: GoalTerm, field: str, remaining: dict[str, int]) -> int:
    """Checks one term; returns how many objects it takes."""
    _require(term.kind in TERM_KINDS, f"{field}.kind", " or ".join(TERM_KINDS), term.kind)
    _require(term.object_class in remaining, f"{field}.object_class",
             "one of the objects' names " + str(list(remaining)), term.object_class)
    left = remaining[term.object_class]
    _require(0 <= term.count <= left, f"{field}.count",
             f"0 (all) to {left} (the objects of the class left)", term.count)
    taken = term.count or left
    _require(taken > 0, f"{field}.object_class", "a class with objects left", term.object_class)
    _require(len(term.nearest_to) in (0, 2), f"{field}.nearest_to", "[] or [x, y]",
             term.nearest_to)
    _require(len(term.goals) > 0, f"{field}.goals", "at least one goal pose", [])
    for j, goal in enumerate(term.goals):
        _vector(goal, 3, f"{field}.goals[{j}]")
    if term.kind == "euclidean":
        _require(len(term.goals) in (1, taken), f"{field}.goals",
                 f"1 shared goal or {taken} goals (one per object)", len(term.goals))
    else:
        _require(taken % len(term.goals) == 0, f"{field}.goals",
                 f"a number of goals dividing the {taken} objects", len(term.goals))
    _vector(term.weights, 3, f"{field}.weights")
    _require(all(w >= 0 for w in term.weights), f"{field}.weights", "non-negative weights",
             term.weights)
    _require(term.tolerance > 0, f"{field}.tolerance", "a positive number", term.tolerance)
    return taken


def _validate_planner(p: PlannerParams) -> None:
    _require(p.method in METHODS, "planner.method", " or ".join(METHODS), p.method)
    _require(p.velocity_set in VELOCITY_SETS, "planner.velocity_set",
             " or ".join(VELOCITY_SETS), p.velocity_set)
    _require(p.greedy_distance > 0, "planner.greedy_distance", "a positive number",
             p.greedy_distance)
    _require(p.random_distance > 0, "planner.random_distance", "a positive number",
             p.random_distance)
    _require(0 <= p.greedy_probability <= 1, "planner.greedy_probability", "a number in [0, 1]",
             p.greedy_probability)
    _require(p.temperature > 0, "planner.temperature", "a positive number", p.temperature)
    _require(p.search_length >= 1, "planner.search_length", "an integer >= 1", p.search_length)
    _require(p.time_limit > 0, "planner.time_limit", "a positive number", p.time_limit)

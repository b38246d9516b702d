"""Loads and validates rearrangement problem files (the schema: `planning.rearrangement.problem`).

File reading lives here, in `systems`, so that `planning` stays free of I/O."""

from pathlib import Path

from planning.rearrangement.problem import Problem
from planning.rearrangement.validate import validate_problem
from systems.errors import ScenarioError
from systems.paths import SCENARIOS_DIR
from systems.yaml_schema import load_checked, read_checked

PROBLEMS_DIR = SCENARIOS_DIR / "rearrangement"
"""Where problems named without a path are looked up."""


class ProblemError(ScenarioError):
    """A problem file is unreadable or invalid; the message is one line naming the file."""


def resolve_problem(name: str | Path) -> Path:
    """The file of a problem named by path, or by name in scenarios/rearrangement/."""
    path = Path(name)
    if path.suffix in (".yaml", ".yml") or path.parent != Path("."):
        return path
    return PROBLEMS_DIR / f"{name}.yaml"


def load_problem(name: str | Path) -> Problem:
    """Reads and validates a problem file (a path, or a name in scenarios/rearrangement/).

    Raises ProblemError with one line: the file, the field and what was expected."""
    path = resolve_problem(name)
    node = read_checked(path, Problem, ProblemError, "problem file")
    problem = load_checked(path, node, Problem, ProblemError)
    problem.name = problem.name or path.stem
    try:
        validate_problem(problem)
    except ValueError as e:
        raise ProblemError(f"{path}: {e}") from None
    return problem

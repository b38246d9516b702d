"""Primitive scene files (`scenarios/primitives/<case>.yaml`): one rigid object and its
contacts, loaded into a `planning.primitives.ContactSystem` (thesis section 5.3.3).

A scene is one of two forms (`PrimitivesScene`), as for `primitives modes`: point contacts on
the object (`contacts`, each with a point, an inward normal, its `kind` (environment or
manipulator), `friction` and `force_max`), or Drake models (`directives`) whose contacts
SceneGraph finds (the object is the free body `body`; contacts with a body of `manipulators`
are manipulator contacts). Both carry the object's `mass`, `gravity` and centre of mass.
Every value is checked; a bad file raises `PrimitivesSceneError`, one line
`file:line: field: expected ..., got ...`.

Run scenarios (`PrimitivesScenario`, marker field `primitive_task:`) live in the same folder;
this loader refuses them with one line.
"""

import dataclasses as dc
import math
from pathlib import Path

import numpy as np
from pydrake.multibody.parsing import (
    ModelDirective,
)

from planning.primitives.system import KINDS, ContactSystem
from planning.value_checks import (
    NON_NEGATIVE,
    POSITIVE,
    POSITIVE_OR_INF,
    Check,
    one_of,
    vector,
)
from systems.errors import ScenarioError
from systems.models import model_diagram
from systems.paths import SCENARIOS_DIR
from systems.scenario_files import FieldLocator, find_file, has_field, resolve_model_file
from systems.yaml_schema import load_checked, read_checked

SCENES_DIR = SCENARIOS_DIR / "primitives"
RUN_MARKER = "primitive_task"  # the field that makes a file a run scenario, not a scene


class PrimitivesSceneError(ScenarioError):
    """A primitive scene file is malformed: one line naming the file, the line and the
    field."""


@dc.dataclass
class PrimitiveContact:
    """One point contact on the object (world-aligned body frame, at the body origin)."""

    # Contact point p_i relative to the body origin, metres (3 numbers).
    point: list[float] = dc.field(default_factory=list)
    # Contact normal n_i pointing into the object (normalized on loading; not zero).
    normal: list[float] = dc.field(default_factory=list)
    # 'environment' (a contact of the mode lattice) or 'manipulator' (a following contact).
    kind: str = "environment"
    # Coulomb friction coefficient mu_i >= 0.
    friction: float = 0.3
    # Largest normal force of a manipulator contact, newtons (.inf, the default: none).
    force_max: float = math.inf
    # Gap phi_i >= 0 of an environment contact not yet touching (section 4.7), metres.
    gap: float = 0.0

    __checks__ = {"point": vector(3), "normal": vector(3), "kind": one_of(*KINDS),
                  "friction": NON_NEGATIVE, "force_max": POSITIVE_OR_INF, "gap": NON_NEGATIVE}


@dc.dataclass
class PrimitivesScene:
    """A primitive scene: exactly one of `contacts` or `directives`."""

    # The scene's name (run folder); the file's stem when empty.
    name: str = ""
    # Dimension of the scene: 3 only (twist V = [v; w], d = 6).
    dimension: int = 3
    # Tangent planes k per contact (eq. 4.3; friction cones of 2k generators, eq. 5.10).
    tangent_planes: int = 2
    # Mass of the object, kg (a `directives` scene takes the model's).
    mass: float = 1.0
    # Gravity, m/s^2, world frame (a `directives` scene takes the plant's).
    gravity: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, -9.81])
    # Centre of mass relative to the body origin, metres (world frame).
    com: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    # Size of the object's box for the --show replay, metres; empty: the contacts' extent.
    size: list[float] = dc.field(default_factory=list)
    # Point contacts on the object.
    contacts: list[PrimitiveContact] = dc.field(default_factory=list)
    # Model scene: Drake model directives (files are package://primitives/... URLs or paths
    # relative to the scene file); the object is the free body `body`.
    directives: list[ModelDirective] = dc.field(default_factory=list)
    # Model scene: the object's body name.
    body: str = ""
    # Model scene: bodies whose contacts with the object are manipulator contacts.
    manipulators: list[str] = dc.field(default_factory=list)
    # Model scene: friction of environment and manipulator contacts.
    environment_friction: float = 0.3
    manipulator_friction: float = 0.8
    # Model scene: normal-force limit of manipulator contacts, N (.inf: none).
    manipulator_force_max: float = math.inf
    # Model scene: pairs closer than this (m) are contacts; their distance is the gap.
    margin: float = 1e-4

    __checks__ = {"dimension": Check("3 (only 3D scenes)", lambda v: v == 3),
                  "tangent_planes": Check("an integer >= 1", lambda v: v >= 1),
                  "mass": POSITIVE, "gravity": vector(3), "com": vector(3),
                  "size": vector(0, 3, item=POSITIVE), "environment_friction": NON_NEGATIVE,
                  "manipulator_friction": NON_NEGATIVE,
                  "manipulator_force_max": POSITIVE_OR_INF, "margin": NON_NEGATIVE}


@dc.dataclass
class LoadedScene:
    """A checked scene, its contact system and what the replay draws."""

    scene: PrimitivesScene
    path: Path
    system: ContactSystem
    size: np.ndarray  # (3,) the object's box, metres


def resolve_scene_path(name: str) -> Path:
    """A path as given, else `scenarios/primitives/<name>[.yaml]`."""
    return find_file(name, SCENES_DIR, "scene file")


def load_scene(path: str | Path) -> LoadedScene:
    """Reads, checks and builds the scene file `path` (see the module docstring)."""
    path = Path(path)
    if has_field(path, RUN_MARKER):
        raise PrimitivesSceneError(f"{path}: {RUN_MARKER}: this is a run scenario "
                                   "(use `primitives run`), not a primitive scene")
    node = read_checked(path, PrimitivesScene, PrimitivesSceneError, "scene file")
    scene = load_checked(path, node, PrimitivesScene, PrimitivesSceneError)
    scene.name = scene.name or path.stem
    where = FieldLocator.of(path, node)
    _check(scene, where)
    system = _point_system(scene, where) if scene.contacts else _model_system(scene, path,
                                                                              where)
    return LoadedScene(scene, path, system, _size(scene, system))


def _error(where: FieldLocator, field: str, message: str) -> PrimitivesSceneError:
    return PrimitivesSceneError(str(where.error(field, message)))


def _check(scene: PrimitivesScene, where: FieldLocator) -> None:
    """The checks of several fields together (each field's own are the schema's)."""
    kinds = [k for k in ("contacts", "directives") if getattr(scene, k)]
    if len(kinds) != 1:
        got = ", ".join(kinds) if kinds else "none"
        raise _error(where, "contacts", f"expected exactly one of contacts or directives, "
                     f"got {got}")
    if scene.dimension != 3:
        raise _error(where, "dimension", f"expected 3, got {scene.dimension}")
    if not scene.tangent_planes >= 1:
        raise _error(where, "tangent_planes", f"expected an integer >= 1, got "
                     f"{scene.tangent_planes}")
    for field in ("mass", "environment_friction", "manipulator_friction", "margin"):
        value = getattr(scene, field)
        ok, bound = (value > 0, "> 0") if field == "mass" else (value >= 0, ">= 0")
        if not (math.isfinite(value) and ok):
            raise _error(where, field, f"expected a finite number {bound}, got {value}")
    for field in ("gravity", "com"):
        _vector(where, field, getattr(scene, field))
    if scene.size:
        _vector(where, "size", scene.size)
        if min(scene.size) <= 0:
            raise _error(where, "size", f"expected 3 positive numbers, got {scene.size}")
    for i, c in enumerate(scene.contacts):
        field = f"contacts[{i}]"
        _vector(where, f"{field}.point", c.point)
        _vector(where, f"{field}.normal", c.normal)
        if np.linalg.norm(c.normal) < 1e-9:
            raise _error(where, f"{field}.normal", f"expected a non-zero vector, got "
                         f"{c.normal}")
        if c.kind not in KINDS:
            raise _error(where, f"{field}.kind", f"expected one of {', '.join(KINDS)}, got "
                         f"'{c.kind}'")
        if not (math.isfinite(c.friction) and c.friction >= 0):
            raise _error(where, f"{field}.friction", f"expected a finite number >= 0, got "
                         f"{c.friction}")
        if math.isnan(c.force_max) or not c.force_max > 0:
            raise _error(where, f"{field}.force_max", f"expected a positive number or .inf, "
                         f"got {c.force_max}")
        if not (math.isfinite(c.gap) and c.gap >= 0):
            raise _error(where, f"{field}.gap", f"expected a finite number >= 0, got {c.gap}")
    if scene.contacts and not any(c.kind == "environment" for c in scene.contacts):
        raise _error(where, "contacts", "expected at least one environment contact")
    if scene.directives and not scene.body:
        raise _error(where, "body", "expected the name of the object's free body")


def _vector(where: FieldLocator, field: str, value: list[float]) -> None:
    if len(value) != 3 or not all(math.isfinite(x) for x in value):
        raise _error(where, field, f"expected 3 finite numbers, got {value}")


def _point_system(scene: PrimitivesScene, where: FieldLocator) -> ContactSystem:
    c = scene.contacts
    try:
        return ContactSystem.from_points(
            [x.point for x in c], [x.normal for x in c], [x.kind for x in c],
            [x.friction for x in c], [x.force_max for x in c], [x.gap for x in c],
            mass=scene.mass, gravity=scene.gravity, com=scene.com,
            tangent_planes=scene.tangent_planes)
    except ValueError as e:
        raise _error(where, "contacts", str(e)) from None


def build_model_plant(scene: PrimitivesScene, path: Path, meshcat=None):
    """(diagram, plant, root context) of a `directives` scene; with ``meshcat``, drawn."""
    directives = [_resolved(d, path, i) for i, d in enumerate(scene.directives)]
    try:
        diagram, plant = model_diagram(directives, meshcat)
    except ValueError as e:
        raise PrimitivesSceneError(f"{path}: directives: {e}") from None
    return diagram, plant, diagram.CreateDefaultContext()


def _resolved(directive: ModelDirective, path: Path, i: int) -> ModelDirective:
    for kind in ("add_model", "add_directives"):
        item = getattr(directive, kind)
        if item is None:
            continue
        try:
            item.file = resolve_model_file(item.file, path)
        except ValueError as e:
            raise PrimitivesSceneError(f"{path}: directives[{i}].{kind}.file: {e}") from None
    return directive


def _model_system(scene: PrimitivesScene, path: Path, where: FieldLocator) -> ContactSystem:
    _, plant, root = build_model_plant(scene, path)
    context = plant.GetMyContextFromRoot(root)
    for field, names in (("body", [scene.body]), ("manipulators", scene.manipulators)):
        for name in names:
            if not plant.HasBodyNamed(name):
                raise _error(where, field, f"expected a body of the models, got '{name}'")
    try:
        system = ContactSystem.from_plant(
            plant, context, scene.body, scene.manipulators,
            {"environment": scene.environment_friction,
             "manipulator": scene.manipulator_friction},
            {"manipulator": scene.manipulator_force_max}, scene.margin, scene.tangent_planes)
    except ValueError as e:
        raise _error(where, "body", str(e)) from None
    if len(system.environment) == 0:
        raise _error(where, "directives", f"expected the object '{scene.body}' to touch its "
                     "environment; SceneGraph found no environment contact")
    return system


def _size(scene: PrimitivesScene, system: ContactSystem) -> np.ndarray:
    if scene.size:
        return np.array(scene.size, float)
    pts = np.asarray(system.points, float).reshape(-1, 3)
    extent = 2.0 * np.max(np.abs(pts), axis=0) if len(pts) else np.ones(3)
    return np.maximum(extent, 0.05 * max(float(extent.max()), 1e-3))


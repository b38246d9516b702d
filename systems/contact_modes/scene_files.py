"""Contact-mode scene files (`scenarios/contact_modes/`) and their contact rows.

A scene file is one of three kinds (`ModesScene`): contacts on one rigid body (`contacts`,
rows of eqs. 4.1-4.4), raw rows (`normal_rows`, `tangent_rows`, `gaps`), or a Drake model
scene (`directives`) whose contacts SceneGraph finds (`planning.contact_modes.drake_rows`).
Bad scene files raise `ModesSceneError`: one line naming the file, the line and the field.
"""

import dataclasses as dc
from pathlib import Path

import numpy as np
from pydrake.multibody.parsing import (
    ModelDirective,
)

from planning.contact_modes import (
    ContactRows,
    contact_rows_from_points,
)
from planning.contact_modes.drake_rows import (
    PlantContact,
    contact_jacobians,
    contact_rows_from_plant,
)
from planning.value_checks import NON_NEGATIVE, NON_NEGATIVE_INT, Check, vector
from systems.errors import ScenarioError
from systems.models import model_diagram
from systems.paths import SCENARIOS_DIR
from systems.scenario_files import FieldLocator, find_file, resolve_model_file
from systems.yaml_schema import load_checked, read_checked, read_yaml

SCENES_DIR = SCENARIOS_DIR / "contact_modes"


class ModesSceneError(ScenarioError):
    """A contact-mode scene file is malformed: one line naming the file and the field."""


@dc.dataclass
class ContactSpec:
    """One point contact on the rigid body of a `contacts` scene (body frame)."""

    # Contact point p in the body frame: 3 coordinates (2 in a 2D scene).
    point: list[float] = dc.field(default_factory=list)
    # Contact normal n pointing into the body (need not be unit length).
    normal: list[float] = dc.field(default_factory=list)
    # Optional first tangent direction t_x (3D only), projected on the contact plane; empty:
    # the first of the body x, y axes not parallel to n.
    tangent: list[float] = dc.field(default_factory=list)
    # Gap phi >= 0 of a contact not yet touching (its constraint is N x >= -phi, section 4.7).
    gap: float = 0.0

    __checks__ = {"point": vector(2, 3), "normal": vector(2, 3), "tangent": vector(0, 3),
                  "gap": NON_NEGATIVE}


@dc.dataclass
class ModesScene:
    """A contact-mode scene: exactly one of `contacts`, `normal_rows` or `directives`."""

    # The scene's name (run folder); the file's stem when empty.
    name: str = ""
    # Dimension of a `contacts` scene: 3 (twist [v; w], d = 6) or 2 ([vx, vy, w], d = 3).
    dimension: int = 3
    # Tangent planes k per contact for `contacts` and `directives` scenes (eq. 4.3).
    tangent_planes: int = 2
    # Contacts on one rigid body, the twist taken at the body origin.
    contacts: list[ContactSpec] = dc.field(default_factory=list)
    # Raw normal rows N (n x d) of the generalized velocity.
    normal_rows: list[list[float]] = dc.field(default_factory=list)
    # Raw tangent rows T (n x k x d), k the same for every contact.
    tangent_rows: list[list[list[float]]] = dc.field(default_factory=list)
    # Gaps phi (n) of the raw rows; empty: all touching.
    gaps: list[float] = dc.field(default_factory=list)
    # Model scene: Drake model directives (add_model with default_free_body_pose and
    # default_joint_positions; add_weld to the world makes a body fixed). Files are
    # package://primitives/... URLs or paths relative to the scene file.
    directives: list[ModelDirective] = dc.field(default_factory=list)
    # Joints of a model scene whose velocity is locked at zero (their columns are zero).
    locked_joints: list[str] = dc.field(default_factory=list)
    # Pairs of a model scene closer than this (m) are contacts; their distance is the gap.
    margin: float = 1e-4

    __checks__ = {"dimension": Check("2 or 3", lambda v: v in (2, 3)),
                  "tangent_planes": NON_NEGATIVE_INT, "gaps": NON_NEGATIVE, "margin": NON_NEGATIVE}


@dc.dataclass
class SceneRows:
    """The rows of a loaded scene and what is needed to draw them."""

    rows: ContactRows  # Normal/tangent rows on the generalized velocity.
    points: np.ndarray  # (n, 3) world position of each contact (for drawing).
    velocity_maps: np.ndarray  # (n, 3, d): world velocity of contact i is velocity_maps[i] @ x.
    # A model scene and its file (to rebuild it with a visualizer), else None.
    model: tuple | None = None


def resolve_scene_path(name: str) -> Path:
    """A path as given, else `scenarios/contact_modes/<name>[.yaml]`."""
    return find_file(name, SCENES_DIR, "scene file")


def load_scene(path: str | Path) -> ModesScene:
    """Reads and type-checks a scene file (Drake's yaml_load_typed after a schema check)."""
    path = Path(path)
    node = read_checked(path, ModesScene, ModesSceneError, "scene file")
    scene = load_checked(path, node, ModesScene, ModesSceneError)
    scene.name = scene.name or path.stem
    _check_kind(scene, path)
    if scene.contacts:
        _check_contacts(scene, path)
    return scene


def _error(path: Path, field: str, message: str) -> ModesSceneError:
    """`file:line: field: message`, the line found in the scene file (read again: errors
    only)."""
    try:
        node = read_yaml(path, ModesSceneError, "scene file", allow_empty=True)
    except ModesSceneError:
        node = None
    return ModesSceneError(str(FieldLocator.of(path, node).error(field, message)))


def _check_kind(scene: ModesScene, path: Path) -> None:
    kinds = [k for k in ("contacts", "normal_rows", "directives") if getattr(scene, k)]
    if len(kinds) != 1:
        got = ", ".join(kinds) if kinds else "none"
        raise _error(path, "(top level)" if not kinds else kinds[-1], f"expected exactly one "
                     f"of contacts, normal_rows or directives, got {got}")
    if scene.tangent_rows and not scene.normal_rows:
        raise _error(path, "tangent_rows", "expected normal_rows with it, got none")


def _check_contacts(scene: ModesScene, path: Path) -> None:
    """The contacts of a `contacts` scene: `dimension` numbers each, nonzero normals."""
    dim = scene.dimension
    if dim not in (2, 3):
        raise _error(path, "dimension", f"expected 2 or 3, got {dim}")
    for i, c in enumerate(scene.contacts):
        for name in ("point", "normal"):
            if len(getattr(c, name)) != dim:
                raise _error(path, f"contacts[{i}].{name}", f"expected {dim} numbers "
                             f"(dimension {dim}), got {getattr(c, name)}")
        if not any(c.normal):
            raise _error(path, f"contacts[{i}].normal", f"expected a nonzero normal, got "
                         f"{c.normal}")
        if c.tangent and (dim == 2 or len(c.tangent) != 3):
            raise _error(path, f"contacts[{i}].tangent", f"expected 3 numbers (3D only), got "
                         f"{c.tangent}")
        if not c.gap >= 0:
            raise _error(path, f"contacts[{i}].gap", f"expected >= 0, got {c.gap}")


def scene_rows(scene: ModesScene, path: Path, tangent_planes: int | None = None) -> SceneRows:
    """The contact rows of a loaded scene (``tangent_planes`` overrides the scene's k)."""
    k = scene.tangent_planes if tangent_planes is None else tangent_planes
    if k < 0:
        if tangent_planes is not None:
            raise ModesSceneError(f"--tangent-planes: expected an integer >= 0, got {k}")
        raise _error(path, "tangent_planes", f"expected an integer >= 0, got {k}")
    if scene.contacts:
        return _point_rows(scene, path, k)
    if scene.normal_rows:
        return _raw_rows(scene, path, tangent_planes)
    return _model_rows(scene, path, k)


def _point_rows(scene: ModesScene, path: Path, k: int) -> SceneRows:
    dim = scene.dimension
    _check_contacts(scene, path)
    pts = np.array([c.point for c in scene.contacts], float)
    nrm = np.array([c.normal for c in scene.contacts], float)
    tangents = _tangents(scene.contacts, nrm) if dim == 3 else None
    gaps = np.array([c.gap for c in scene.contacts])
    try:
        rows = contact_rows_from_points(pts, nrm, tangents, None if dim == 2 else k, dim, gaps)
    except ValueError as e:
        raise _error(path, "contacts", str(e)) from None
    p3 = np.column_stack([pts, np.zeros(len(pts))]) if dim == 2 else pts
    return SceneRows(rows, p3, _rigid_velocity_maps(p3, dim))


def _tangents(contacts: list[ContactSpec], normals: np.ndarray) -> np.ndarray | None:
    """Given tangents; contacts without one get the default axis (x, or y when n is along x)."""
    if not any(c.tangent for c in contacts):
        return None
    unit = normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    out = []
    for c, n in zip(contacts, unit, strict=True):
        out.append(c.tangent if c.tangent else [0.0, 1.0, 0.0] if abs(n[0]) > 1 - 1e-9
                   else [1.0, 0.0, 0.0])
    return np.array(out, float)


def _rigid_velocity_maps(points: np.ndarray, dim: int) -> np.ndarray:
    """Point velocity v + w x p of the twist x = [v; w] (3D) or [vx, vy, w] (2D), (n, 3, d)."""
    n = len(points)
    if dim == 2:
        maps = np.zeros((n, 3, 3))
        maps[:, 0, 0] = maps[:, 1, 1] = 1.0
        maps[:, 0, 2], maps[:, 1, 2] = -points[:, 1], points[:, 0]
        return maps
    maps = np.zeros((n, 3, 6))
    maps[:, :, :3] = np.eye(3)
    px, py, pz = points.T
    z = np.zeros(n)
    maps[:, :, 3:] = -np.stack([np.stack([z, -pz, py], 1), np.stack([pz, z, -px], 1),
                                np.stack([-py, px, z], 1)], 1)
    return maps


def _raw_rows(scene: ModesScene, path: Path, k_override: int | None) -> SceneRows:
    try:
        normal = np.array(scene.normal_rows, dtype=float)
        n = normal.shape[0]
        tangent = (np.array(scene.tangent_rows, dtype=float) if scene.tangent_rows
                   else np.zeros((n, 0, normal.shape[1] if normal.ndim == 2 else 0)))
    except ValueError:
        raise _error(path, "normal_rows", "expected rows of equal length (and tangent_rows "
                     "of k rows each), got rows of unequal length") from None
    if k_override is not None and tangent.ndim == 3 and tangent.shape[1] != k_override:
        raise ModesSceneError(f"--tangent-planes: expected the scene's {tangent.shape[1]} "
                              f"tangent rows per contact ({path}), got {k_override}")
    try:
        rows = ContactRows(normal, tangent, np.array(scene.gaps, float) if scene.gaps else None)
    except ValueError as e:
        raise _error(path, "normal_rows", str(e)) from None
    points = np.column_stack([1.5 * np.arange(n), np.zeros(n), np.zeros(n)])
    maps = np.zeros((n, 3, rows.dimension))  # Drawn as (T_1 x, T_2 x, N x) at a row of points.
    maps[:, 2] = rows.normal
    maps[:, : min(2, rows.tangent_planes)] = rows.tangent[:, :2]
    return SceneRows(rows, points, maps)


def build_model_scene(scene: ModesScene, path: Path, meshcat=None):
    """(diagram, plant, plant context) of a model scene; with ``meshcat``, a visualizer too."""
    directives = [_resolved(d, path, i) for i, d in enumerate(scene.directives)]
    try:
        diagram, plant = model_diagram(directives, meshcat)
    except ValueError as e:
        raise _error(path, "directives", str(e)) from None
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    for name in scene.locked_joints:
        if not plant.HasJointNamed(name):
            field = f"locked_joints[{scene.locked_joints.index(name)}]"
            raise _error(path, field, f"expected a joint of the models, got '{name}'")
        plant.GetJointByName(name).Lock(plant_context)
    return diagram, plant, context


def _resolved(directive: ModelDirective, path: Path, i: int) -> ModelDirective:
    """Relative model files made absolute (file:// URLs); missing files are errors."""
    for kind in ("add_model", "add_directives"):
        item = getattr(directive, kind)
        if item is None:
            continue
        try:
            item.file = resolve_model_file(item.file, path)
        except ValueError as e:
            raise _error(path, f"directives[{i}].{kind}.file",
                         f"expected a model file, got '{item.file}' ({e})") from None
    return directive


def _model_rows(scene: ModesScene, path: Path, k: int) -> SceneRows:
    diagram, plant, context = build_model_scene(scene, path)
    plant_context = plant.GetMyContextFromRoot(context)
    try:
        found = contact_rows_from_plant(plant, plant_context, k, scene.margin)
    except ValueError as e:
        raise _error(path, "directives", str(e)) from None
    return SceneRows(found.rows, _contact_points(found.contacts),
                     _model_velocity_maps(plant, plant_context, found.contacts),
                     (scene, path))


def _contact_points(contacts: list[PlantContact]) -> np.ndarray:
    return np.array([c.point_a for c in contacts]).reshape(-1, 3)


def _model_velocity_maps(plant, plant_context, contacts: list[PlantContact]) -> np.ndarray:
    if not contacts:
        return np.zeros((0, 3, plant.num_velocities()))
    return contact_jacobians(plant, plant_context, contacts)



"""Contact rows of a Drake MultibodyPlant (thesis eqs. 4.1-4.4 for multibody systems).

The generalized velocity x is the plant's v (all of it: floating bases, joints). Contact i
between body A and body B, with unit normal n pointing from B into A, has the normal row
N_i = n^T (J_A(p_A) - J_B(p_B)) and tangent rows T_ij = t_j^T (J_A(p_A) - J_B(p_B)), where J is
the translational Jacobian of the contact point fixed on each body (Drake's
`CalcJacobianTranslationalVelocity`, one call per body for all its points) and t_j are the
tangent directions of eq. 4.3 in the world frame. Bodies welded to the world and locked joints
contribute nothing (their Jacobian columns are zero).

Contacts come from SceneGraph: pairs within ``margin`` by signed distance (gap contacts keep
their distance as gap phi, section 4.7); a face contact between two boxes becomes one point
contact per box corner touching the other box (the four corners of a resting face, as in the
thesis' Box-# examples, section 4.8). Signed distance between a HalfSpace and a Box is not
supported by Drake: model grounds as large thin boxes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from pydrake.geometry import Box
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex, JacobianWrtVariable, JointIndex

from planning.contact_modes.rows import ContactRows, tangent_directions

if TYPE_CHECKING:  # planning/ needs no Systems: the Context is only a type here
    from pydrake.systems.framework import Context

_CORNERS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)


@dataclass(frozen=True)
class PlantContact:
    """One point contact: the normal points from body B into body A (A separates along it)."""

    body_a: int  # BodyIndex of A (as int).
    body_b: int  # BodyIndex of B.
    point_a: np.ndarray  # (3,) contact point on A, world frame.
    point_b: np.ndarray  # (3,) contact point on B, world frame (= point_a when touching).
    normal: np.ndarray  # (3,) unit normal from B into A, world frame.
    gap: float  # distance phi >= 0 between the points (0 when touching).
    name: str  # "geometry_a/geometry_b".


@dataclass(frozen=True)
class PlantContactRows:
    """Rows of a plant's contacts: ``rows`` (d = plant.num_velocities()) and their contacts."""

    rows: ContactRows
    contacts: list[PlantContact]


def find_contacts(
    plant: MultibodyPlant, context: Context, margin: float = 1e-4, touch_tol: float = 1e-9
) -> list[PlantContact]:
    """Point contacts of all collision pairs closer than ``margin`` (SceneGraph candidates).

    Distances below ``touch_tol`` count as touching (gap 0). Pairs of bodies that are both
    welded to the world are skipped. ``context`` is the plant's context (in a Diagram with its
    SceneGraph).
    """
    query = plant.get_geometry_query_input_port().Eval(context)
    inspector = query.inspector()
    anchored = {int(b.index()) for b in plant.GetBodiesWeldedTo(plant.world_body())}
    anchored.add(int(plant.world_body().index()))
    found = []
    for body_b, body_a, name, id_a, id_b in _oriented_pairs(plant, inspector, anchored):
        shape_a, shape_b = inspector.GetShape(id_a), inspector.GetShape(id_b)
        if isinstance(shape_a, Box) and isinstance(shape_b, Box):
            pairs = _box_box(query, inspector, id_a, id_b, margin)
        else:
            pairs = _signed_distance(query, id_a, id_b, margin, name)
        for p_a, p_b, n, phi in pairs:
            gap = phi if phi > touch_tol else 0.0
            found.append(PlantContact(body_a, body_b, p_a, p_b, n, gap, name))
    return found


def _oriented_pairs(plant, inspector, anchored: set[int]) -> list[tuple]:
    """Candidate pairs as (body B, body A, name, id A, id B), B anchored or the earlier body,
    sorted by bodies and names (a deterministic contact order)."""
    out = []
    for id_a, id_b in inspector.GetCollisionCandidates():
        body_a = int(plant.GetBodyFromFrameId(inspector.GetFrameId(id_a)).index())
        body_b = int(plant.GetBodyFromFrameId(inspector.GetFrameId(id_b)).index())
        if body_a in anchored and body_b in anchored:
            continue
        if body_a in anchored or (body_b not in anchored and body_b > body_a):
            id_a, id_b, body_a, body_b = id_b, id_a, body_b, body_a
        name = f"{inspector.GetName(id_a)}/{inspector.GetName(id_b)}"
        out.append((body_b, body_a, name, id_a, id_b))
    return sorted(out, key=lambda t: t[:3])


def _signed_distance(query, id_a, id_b, margin: float, name: str) -> list[tuple]:
    """Closest points of a (non box-box) pair as a single contact, when within the margin."""
    try:
        sd = query.ComputeSignedDistancePairClosestPoints(id_a, id_b)
    except RuntimeError as e:
        raise ValueError(f"{name}: signed distance not supported by Drake ({e})") from None
    if sd.distance > margin:
        return []
    p_a = query.GetPoseInWorld(id_a).multiply(sd.p_ACa)
    p_b = query.GetPoseInWorld(id_b).multiply(sd.p_BCb)
    return [(p_a, p_b, np.asarray(sd.nhat_BA_W, float), max(float(sd.distance), 0.0))]


def _box_box(query, inspector, id_a, id_b, margin: float) -> list[tuple]:
    """Corners of A within the margin of box B, then corners of B within the margin of A."""
    half_a = np.asarray(inspector.GetShape(id_a).size()) / 2
    half_b = np.asarray(inspector.GetShape(id_b).size()) / 2
    x_a, x_b = query.GetPoseInWorld(id_a), query.GetPoseInWorld(id_b)
    out = _corners_near(x_a, half_a, x_b, half_b, margin, flip=False)
    seen = [c[0] for c in out]
    for p_b, p_a, n, phi in _corners_near(x_b, half_b, x_a, half_a, margin, flip=True):
        if all(np.linalg.norm(p_b - s) > 1e-9 for s in seen):
            out.append((p_a, p_b, n, phi))
    return out


def _corners_near(x_c, half_c, x_o, half_o, margin: float, flip: bool) -> list[tuple]:
    """(corner, closest point on the other box, normal into the corner's box, distance)."""
    corners = x_c.multiply((_CORNERS * half_c).T).T
    rot = x_o.rotation().matrix()
    local = (corners - x_o.translation()) @ rot
    q = np.abs(local) - half_o
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
    phi = outside + np.minimum(q.max(axis=1), 0.0)
    out = []
    for i in np.flatnonzero(np.abs(phi) <= margin):
        if outside[i] > 0:
            n_local = np.sign(local[i]) * np.maximum(q[i], 0.0) / outside[i]
        else:
            axis = int(np.argmax(q[i]))
            n_local = np.zeros(3)
            n_local[axis] = 1.0 if local[i, axis] >= 0 else -1.0
        n = rot @ n_local
        closest = corners[i] - max(phi[i], 0.0) * n
        out.append((corners[i], closest, -n if flip else n, max(float(phi[i]), 0.0)))
    return out


def contact_jacobians(
    plant: MultibodyPlant, context: Context, contacts: list[PlantContact]
) -> np.ndarray:
    """(n, 3, nv) Jacobians of the relative velocity v_A(p_A) - v_B(p_B) of each contact.

    Points are grouped by body: one `CalcJacobianTranslationalVelocity` call per body. Columns of
    locked joints are zero.
    """
    nv = plant.num_velocities()
    jac = np.zeros((len(contacts), 3, nv))
    by_body: dict[int, list[tuple[int, np.ndarray, float]]] = {}
    for i, c in enumerate(contacts):
        by_body.setdefault(c.body_a, []).append((i, c.point_a, 1.0))
        by_body.setdefault(c.body_b, []).append((i, c.point_b, -1.0))
    world = plant.world_frame()
    for index, items in by_body.items():
        body = plant.get_body(BodyIndex(index))
        if body.index() == plant.world_body().index():
            continue
        x_bw = plant.EvalBodyPoseInWorld(context, body).inverse()
        pts = x_bw.multiply(np.array([p for _, p, _ in items]).T)
        j = plant.CalcJacobianTranslationalVelocity(
            context, JacobianWrtVariable.kV, body.body_frame(), pts, world, world
        ).reshape(len(items), 3, nv)
        for (i, _, sign), ji in zip(items, j, strict=True):
            jac[i] += sign * ji
    jac[:, :, _locked_columns(plant, context)] = 0.0
    return jac


def _locked_columns(plant: MultibodyPlant, context: Context) -> np.ndarray:
    cols = []
    for j in range(plant.num_joints()):
        joint = plant.get_joint(JointIndex(j))
        if joint.num_velocities() and joint.is_locked(context):
            start = joint.velocity_start()
            cols.extend(range(start, start + joint.num_velocities()))
    return np.array(cols, dtype=np.int64)


def contact_rows_from_plant(
    plant: MultibodyPlant,
    context: Context,
    tangent_planes: int = 2,
    margin: float = 1e-4,
    contacts: list[PlantContact] | None = None,
) -> PlantContactRows:
    """Normal and tangent rows (eqs. 4.1-4.4) on the plant's generalized velocity v.

    ``contacts`` defaults to `find_contacts(plant, context, margin)`. Tangent frames follow
    `tangent_directions` in the world frame (t_x from the world x axis, or y if n is along x).
    """
    if contacts is None:
        contacts = find_contacts(plant, context, margin)
    nv = plant.num_velocities()
    if not contacts:
        return PlantContactRows(ContactRows(np.zeros((0, nv)), np.zeros((0, tangent_planes, nv))),
                                [])
    jac = contact_jacobians(plant, context, contacts)
    normals = np.array([c.normal for c in contacts])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    tdir = tangent_directions(normals, tangent_planes)
    normal = np.einsum("ni,niv->nv", normals, jac)
    tangent = np.einsum("nki,niv->nkv", tdir, jac)
    gap = np.array([c.gap for c in contacts])
    return PlantContactRows(ContactRows(normal, tangent, gap), list(contacts))

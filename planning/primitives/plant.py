"""A `ContactSystem` from a Drake MultibodyPlant: SceneGraph point contacts of one free body.

Contacts come from `drake_rows.find_contacts` (box-box corners, signed distance otherwise);
their Jacobians from `drake_rows.contact_jacobians` restricted to the body's floating velocity,
which Drake orders [w; v] (world frame, body origin) and this package [v; w].
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from planning.contact_modes.drake_rows import PlantContact, contact_jacobians, find_contacts
from planning.primitives.system import ContactSystem

if TYPE_CHECKING:
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.systems.framework import Context

DEFAULT_FRICTION = {"environment": 0.3, "manipulator": 0.8}


def _index(plant, body) -> int:
    return int(plant.GetBodyByName(body).index()) if isinstance(body, str) else int(
        body.index() if hasattr(body, "index") else body)


def system_from_plant(plant: MultibodyPlant, context: Context, body, manipulators=(),
                      friction: dict | None = None, force_max: dict | None = None,
                      margin: float = 1e-4, tangent_planes: int = 2) -> ContactSystem:
    """Contacts of ``body`` (name, Body or index); contacts with a body of ``manipulators``
    are 'manipulator', the others 'environment'. ``friction`` / ``force_max`` map kinds to
    values (defaults mu 0.3 / 0.8, no force limit). ``context`` is the plant's context."""
    obj = _index(plant, body)
    man = {_index(plant, b) for b in manipulators}
    mu = {**DEFAULT_FRICTION, **(friction or {})}
    fmax = force_max or {}
    b = plant.get_body(type(plant.world_body().index())(obj))
    if not b.is_floating_base_body():
        raise ValueError(f"body {b.name()} must be a free (floating) body")
    x_wb = plant.EvalBodyPoseInWorld(context, b)
    found, kinds, names = [], [], []
    for c in find_contacts(plant, context, margin):
        if obj not in (c.body_a, c.body_b):
            continue
        on_a = c.body_a == obj
        other = c.body_b if on_a else c.body_a
        point = c.point_a if on_a else c.point_b
        normal = c.normal if on_a else -c.normal
        found.append(PlantContact(obj, int(plant.world_body().index()), point, point, normal,
                                  c.gap, c.name))
        kinds.append("manipulator" if other in man else "environment")
        names.append(c.name)
    jac = contact_jacobians(plant, context, found)
    start = b.floating_velocities_start_in_v()
    cols = start + np.array([3, 4, 5, 0, 1, 2])
    origin = x_wb.translation()
    rot = x_wb.rotation().matrix()
    p_bcm = b.CalcCenterOfMassInBodyFrame(context)
    com = rot @ p_bcm
    i_cm = b.CalcSpatialInertiaInBodyFrame(context).Shift(p_bcm).CalcRotationalInertia()
    inertia = rot @ i_cm.CopyToFullMatrix3() @ rot.T
    return ContactSystem(
        np.array([c.point_a - origin for c in found]).reshape(-1, 3),
        np.array([c.normal for c in found]).reshape(-1, 3),
        np.array([mu[k] for k in kinds], float),
        np.array([fmax.get(k, np.inf) for k in kinds], float), tuple(kinds),
        np.array([c.gap for c in found], float), jac[:, :, cols].reshape(-1, 3, 6),
        float(b.get_mass(context)), np.asarray(plant.gravity_field().gravity_vector(), float),
        np.asarray(com, float), tangent_planes, tuple(names), inertia)

"""Support pads: the true pressure distribution of a sliding body, unknown to a planner.

A body lying flat on the table touches it over its whole bottom face, so its pressure is
close to uniform. To give a body a random pressure distribution, `SupportPads` registers
a few small hydroelastic pads on its bottom face at seeded random positions, protruding a
little, so that the body bears on the table through the pads only. Statics puts the centre
of pressure under the centre of mass whatever the pads (the planner's assumption); how the
pressure spreads among the pads is the unknown.
"""

import dataclasses as dc

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    Box,
    ProximityProperties,
    SceneGraph,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from scipy.spatial import ConvexHull

from planning.value_checks import COUNT, NON_NEGATIVE, POSITIVE, SEED
from systems.errors import ScenarioError


@dc.dataclass
class SupportPads:
    """Square pads under a body's bottom face, at random positions."""

    # The body that gets the pads; its bottom face is that of its collision boxes.
    body: str = "rectangle"
    # How many pads.
    count: int = 3
    # Side of each square pad, metres.
    size: float = 0.010
    # How far the pads protrude below the body's bottom face, metres.
    protrusion: float = 0.0005
    # Seed of the pad positions; unset: the scenario's `random_seed`.
    seed: int | None = None
    # Coulomb friction coefficient of the pads (static and dynamic).
    friction: float = 0.35
    # Hydroelastic modulus of the pads, Pa.
    hydroelastic_modulus: float = 5.0e6

    __checks__ = {"count": COUNT, "size": POSITIVE, "protrusion": POSITIVE, "seed": SEED,
                  "friction": NON_NEGATIVE, "hydroelastic_modulus": POSITIVE}


def bottom_face(
    plant: MultibodyPlant, scene_graph: SceneGraph, body_name: str
) -> tuple[np.ndarray, np.ndarray, float]:
    """(lower xy corner, upper xy corner, z of the bottom) of the bounding box of a body's
    collision boxes, in the body frame."""
    body = plant.GetBodyByName(body_name)
    inspector = scene_graph.model_inspector()
    corners = []
    for geometry in plant.GetCollisionGeometriesForBody(body):
        shape = inspector.GetShape(geometry)
        if not isinstance(shape, Box):
            continue
        X_BG = inspector.GetPoseInFrame(geometry)
        half = np.array([shape.width(), shape.depth(), shape.height()]) / 2
        for signs in np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).T.reshape(-1, 3):
            corners.append(X_BG @ (signs * half))
    if not corners:
        raise ScenarioError(f"support_pads.body: '{body_name}' has no collision boxes")
    corners = np.array(corners)
    return corners[:, :2].min(axis=0), corners[:, :2].max(axis=0), float(corners[:, 2].min())


def pad_centres(
    config: SupportPads, lower: np.ndarray, upper: np.ndarray, com: np.ndarray | None = None
) -> np.ndarray:
    """(count, 2) seeded random pad centres keeping each pad inside [lower, upper]. With
    `com` (the centre of mass, xy), draws again until the com lies inside the pads' convex
    hull, so that the body stands on its pads (needs count >= 3)."""
    if config.count < 1 or config.size <= 0 or config.protrusion <= 0:
        raise ScenarioError("support_pads: expected count >= 1, size > 0 and protrusion > 0")
    half = config.size / 2
    if np.any(upper - lower < config.size):
        raise ScenarioError(f"support_pads.size: {config.size} m pads do not fit under the body")
    if com is not None and config.count < 3:
        raise ScenarioError("support_pads.count: a body stands on 3 pads or more")
    rng = np.random.default_rng(0 if config.seed is None else config.seed)
    for _ in range(1000):
        centres = rng.uniform(lower + half, upper - half, size=(config.count, 2))
        if com is None or _inside_hull(centres, np.asarray(com, float), margin=half):
            return centres
    raise ScenarioError("support_pads: found no pad layout that holds the body up")


def _inside_hull(points: np.ndarray, q: np.ndarray, margin: float) -> bool:
    """Whether q lies in the convex hull of points, at least `margin` inside it."""
    hull = ConvexHull(points)
    # Facet equations: normal . x + offset <= 0 inside, with unit normals.
    return bool(np.all(hull.equations[:, :2] @ q + hull.equations[:, 2] <= -margin))


def add_support_pads(plant: MultibodyPlant, scene_graph: SceneGraph, config: SupportPads,
                     random_seed: int = 0):
    """Registers the pads on the body (before `plant.Finalize()`), seeded by the config's
    seed or else `random_seed`; returns their centres in the body frame, (count, 2)."""
    if config.seed is None:
        config = dc.replace(config, seed=random_seed)
    if not plant.HasBodyNamed(config.body):
        raise ScenarioError(f"support_pads.body: no body named '{config.body}' in the plant")
    lower, upper, z_bottom = bottom_face(plant, scene_graph, config.body)
    body = plant.GetBodyByName(config.body)
    com = body.default_com()[:2]
    centres = pad_centres(config, lower, upper, com)
    height = 2.0 * config.protrusion
    properties = ProximityProperties()
    AddCompliantHydroelasticProperties(height, config.hydroelastic_modulus, properties)
    AddContactMaterial(friction=CoulombFriction(config.friction, config.friction),
                       properties=properties)
    for i, (x, y) in enumerate(centres):
        X_BP = RigidTransform([x, y, z_bottom])  # half inside the body, half below
        plant.RegisterCollisionGeometry(
            body, X_BP, Box(config.size, config.size, height), f"support_pad_{i}", properties
        )
        plant.RegisterVisualGeometry(
            body, X_BP, Box(config.size, config.size, height), f"support_pad_{i}",
            np.array([0.9, 0.3, 0.2, 1.0]),
        )
    return centres

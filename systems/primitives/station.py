"""The primitives station: a box on a table, a point finger on an x-y-z gantry and a pose
source, wrapped in one Diagram whose exported ports are the contract a controller uses:

- input  `finger.position`; output `finger.position_measured`,
- output `box.pose_measured` (the pose source's),
- outputs `box.state` (the box's true [q; v], for logging only), `body_poses` and
  `query_object`.

The table is a large thin rigid Box (Drake cannot take the signed distance of a HalfSpace
and a Box) with its top at z = 0; the box is compliant hydroelastic, the finger a rigid
sphere.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    Box,
    Meshcat,
    ProximityProperties,
    Sphere,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import PrismaticJoint, SpatialInertia
from pydrake.systems.framework import Context, Diagram, DiagramBuilder, LeafSystem

from hardware.finger_driver import FINGER_JOINTS, FINGER_PORT_PREFIX
from systems.primitives.scenario import BOX_BODY, PrimitivesScenario
from systems.world import add_observers

TABLE_SIZE = (2.0, 2.0, 0.05)
TABLE_COLOR = (0.85, 0.85, 0.8, 1.0)
BOX_COLOR = (0.8, 0.3, 0.2, 1.0)
FINGER_COLOR = (0.1, 0.3, 0.95, 1.0)


def combined_friction(a: float, b: float) -> float:
    """Drake's friction of a pair of surfaces, 2 a b / (a + b) (0 if both are 0)."""
    return 2.0 * a * b / (a + b) if a + b > 0 else 0.0


@dc.dataclass
class PrimitivesStation:
    """The station Diagram and what a controller and a logger need to know of it."""

    diagram: Diagram
    plant: MultibodyPlant
    pose_source: LeafSystem

    def set_initial_state(self, root: Context, scenario: PrimitivesScenario) -> None:
        """The box at its initial pose at rest, the finger at its initial position."""
        context = self.plant.GetMyMutableContextFromRoot(root)
        box = self.plant.GetBodyByName(BOX_BODY)
        self.plant.SetFreeBodyPose(context, box,
                                   scenario.box.initial_pose.GetDeterministicValue())
        gantry = self.plant.GetModelInstanceByName(scenario.finger_driver.model_name)
        for name, value in zip(FINGER_JOINTS, scenario.finger.initial_position, strict=True):
            self.plant.GetJointByName(name, gantry).set_translation(context, value)
        interpolator = self.diagram.GetSubsystemByName("finger.command_interpolator")
        interpolator.set_initial_position(interpolator.GetMyMutableContextFromRoot(root),
                                          np.asarray(scenario.finger.initial_position, float))


def _proximity(friction: float, dissipation: float, compliant_modulus: float | None,
               size: float) -> ProximityProperties:
    props = ProximityProperties()
    AddContactMaterial(dissipation=dissipation, friction=CoulombFriction(friction, friction),
                       properties=props)
    if compliant_modulus is not None:
        AddCompliantHydroelasticProperties(resolution_hint=size,
                                           hydroelastic_modulus=compliant_modulus,
                                           properties=props)
    else:
        AddRigidHydroelasticProperties(resolution_hint=size, properties=props)
    return props


def add_table(plant: MultibodyPlant, scenario: PrimitivesScenario) -> None:
    """The table: a rigid thin box welded to the world, its top face at z = 0."""
    pose = RigidTransform([0.0, 0.0, -TABLE_SIZE[2] / 2])
    box = Box(*TABLE_SIZE)
    plant.RegisterCollisionGeometry(plant.world_body(), pose, box, "table_collision",
                                    _proximity(scenario.floor_friction,
                                               scenario.box.dissipation, None, 0.1))
    plant.RegisterVisualGeometry(plant.world_body(), pose, box, "table_visual",
                                 np.array(TABLE_COLOR))


def add_box(plant: MultibodyPlant, scenario: PrimitivesScenario) -> None:
    """The box: a free body with a compliant hydroelastic Box geometry."""
    spec = scenario.box
    model = plant.AddModelInstance(BOX_BODY)
    body = plant.AddRigidBody(BOX_BODY, model,
                              SpatialInertia.SolidBoxWithMass(spec.mass, *spec.size))
    shape = Box(*spec.size)
    plant.RegisterCollisionGeometry(body, RigidTransform(), shape, "box_collision",
                                    _proximity(spec.friction, spec.dissipation,
                                               spec.hydroelastic_modulus, min(spec.size)))
    plant.RegisterVisualGeometry(body, RigidTransform(), shape, "box_visual",
                                 np.array(BOX_COLOR))


def add_finger_gantry(plant: MultibodyPlant, scenario: PrimitivesScenario) -> None:
    """Three prismatic carriages from the world origin (joints `FINGER_JOINTS`, so the
    joint positions are the finger's centre) and the finger sphere on the last one."""
    driver, finger = scenario.finger_driver, scenario.finger
    model = plant.AddModelInstance(driver.model_name)
    parent = plant.world_frame()
    body = None
    for name, axis in zip(FINGER_JOINTS, np.eye(3), strict=True):
        body = plant.AddRigidBody(f"{name}_carriage", model, SpatialInertia.SolidSphereWithMass(
            driver.carriage_mass, finger.radius))
        joint = plant.AddJoint(PrismaticJoint(name, parent, body.body_frame(), axis))
        plant.AddJointActuator(name, joint, driver.force_limit)
        parent = body.body_frame()
    sphere = Sphere(finger.radius)
    plant.RegisterCollisionGeometry(body, RigidTransform(), sphere, "finger_collision",
                                    _proximity(finger.friction, scenario.box.dissipation,
                                               None, finger.radius))
    plant.RegisterVisualGeometry(body, RigidTransform(), sphere, "finger_visual",
                                 np.array(FINGER_COLOR))


def build_primitives_station(scenario: PrimitivesScenario, meshcat: Meshcat | None = None
                             ) -> PrimitivesStation:
    """Builds the station Diagram of `scenario`."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    add_table(plant, scenario)
    add_box(plant, scenario)
    add_finger_gantry(plant, scenario)
    scenario.finger_driver.prepare(plant)
    plant.Finalize()
    ports = scenario.finger_driver.add_to(builder, plant)
    builder.ExportInput(ports.position, f"{FINGER_PORT_PREFIX}.position")
    builder.ExportOutput(ports.position_measured, f"{FINGER_PORT_PREFIX}.position_measured")
    builder.ExportOutput(plant.get_state_output_port(plant.GetModelInstanceByName(BOX_BODY)),
                         f"{BOX_BODY}.state")
    pose_source = add_observers(builder, plant, scene_graph, scenario.pose_source,
                                scenario.visualization, meshcat, bodies=[BOX_BODY],
                                random_seed=scenario.random_seed)
    diagram = builder.Build()
    diagram.set_name("primitives_station")
    return PrimitivesStation(diagram, plant, pose_source)

"""The rearrangement station: blocks on a table, a fence pusher on a gantry, and a pose
source, wrapped in one Diagram whose exported ports are the contract a controller uses:

- input  `pusher.position`; outputs `pusher.position_measured`, `pusher.deflection`,
- outputs `block_<i>.pose_measured` for each block,
- outputs `body_poses` (true poses, for logging) and `query_object` (for visualizers).

The world is deliberately unlike the planner's Box2D model (thesis 3.6.4 executes on real
blocks): each block slides on a PlanarJoint with viscous damping for table friction and
touches its neighbours and the fence through hydroelastic contact.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from matplotlib.colors import to_rgba
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    Box,
    GeometryInstance,
    IllustrationProperties,
    Meshcat,
    ProximityProperties,
    Rgba,
    SceneGraph,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    ModelInstanceIndex,
    PlanarJoint,
    PrismaticJoint,
    RevoluteJoint,
    SpatialInertia,
)
from pydrake.systems.framework import Context, Diagram, DiagramBuilder

from hardware.pose_source import SimulatedOptiTrack
from hardware.pusher_driver import (
    GANTRY_JOINTS,
    PUSHER_PORT_PREFIX,
    SLIDE_JOINT,
    PusherDriverConfig,
    apply_pusher_driver_config,
)
from planning.rearrangement.instance import Instance
from systems.errors import ScenarioError
from systems.rearrangement.scenario import BlockPhysics, RearrangementScenario
from systems.world import add_observers

TABLE_COLOR = (0.85, 0.85, 0.8, 1.0)
FENCE_COLOR = (0.2, 0.2, 0.2, 1.0)
# Height of the fence as a fraction of the blocks' height (it pushes their middle).
FENCE_HEIGHT_FRACTION = 0.8
TABLE_THICKNESS = 0.02


def block_name(i: int) -> str:
    """Name of block i's body (and model instance)."""
    return f"block_{i}"


@dc.dataclass
class RearrangementStation:
    """The station Diagram and what a controller and a logger need to know of it."""

    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: SceneGraph
    pose_source: SimulatedOptiTrack
    # Names of the block bodies, in the problem's object order.
    blocks: list[str]
    # Block height and fence height, metres.
    block_height: float
    fence_height: float
    # Metres per problem unit.
    length_unit: float
    # The gantry's model instance.
    gantry: ModelInstanceIndex

    def block_joints(self) -> list[PlanarJoint]:
        """The blocks' PlanarJoints, in the problem's object order."""
        plant = self.plant
        return [plant.GetJointByName(name, plant.GetModelInstanceByName(name))
                for name in self.blocks]

    def set_block_poses(self, root: Context, poses: np.ndarray) -> None:
        """Puts the blocks at `poses` ((n, 3) x, y, theta in problem units), at rest."""
        context = self.plant.GetMyMutableContextFromRoot(root)
        for joint, (x, y, theta) in zip(self.block_joints(), poses, strict=True):
            joint.set_pose(context, np.array([x, y]) * self.length_unit, theta)
            joint.set_translational_velocity(context, np.zeros(2))
            joint.set_angular_velocity(context, 0.0)

    def set_gantry_position(self, root: Context, q: np.ndarray) -> None:
        """Puts the gantry at q = (x, y, z, yaw), the fence's slide at rest at 0."""
        context = self.plant.GetMyMutableContextFromRoot(root)
        for name, value in zip(GANTRY_JOINTS, q, strict=True):
            joint = self.plant.GetJointByName(name, self.gantry)
            setter = joint.set_angle if name == "gantry_yaw" else joint.set_translation
            setter(context, value)

    def true_block_poses(self, root: Context) -> np.ndarray:
        """(n, 3) true block poses in problem units."""
        context = self.plant.GetMyContextFromRoot(root)
        return np.array([[*(joint.get_translation(context) / self.length_unit),
                          joint.get_rotation(context)] for joint in self.block_joints()])


def _proximity(physics: BlockPhysics, compliant: bool, size: float) -> ProximityProperties:
    props = ProximityProperties()
    AddContactMaterial(dissipation=physics.dissipation,
                       friction=CoulombFriction(physics.friction, physics.friction),
                       properties=props)
    if compliant:
        AddCompliantHydroelasticProperties(resolution_hint=size,
                                           hydroelastic_modulus=physics.hydroelastic_modulus,
                                           properties=props)
    else:
        AddRigidHydroelasticProperties(resolution_hint=size, properties=props)
    return props


def add_blocks(plant: MultibodyPlant, instance: Instance, scenario: RearrangementScenario
               ) -> tuple[list[str], float]:
    """One box per object on a PlanarJoint in the table plane; returns names and height."""
    physics, unit = scenario.blocks, scenario.length_unit
    sizes = instance.sizes * unit
    height = physics.height or float(np.min(sizes))
    names = []
    for i, (size, color) in enumerate(zip(sizes, instance.colors, strict=True)):
        name = block_name(i)
        model = plant.AddModelInstance(name)
        mass = physics.density * size[0] * size[1] * height
        body = plant.AddRigidBody(
            name, model, SpatialInertia.SolidBoxWithMass(mass, size[0], size[1], height))
        box = Box(size[0], size[1], height)
        plant.RegisterCollisionGeometry(body, RigidTransform(), box, f"{name}_collision",
                                        _proximity(physics, True, float(min(size))))
        plant.RegisterVisualGeometry(body, RigidTransform(), box, f"{name}_visual",
                                     np.array(to_rgba(color)))
        plane = plant.AddFrame(FixedOffsetFrame(f"{name}_plane", plant.world_frame(),
                                                RigidTransform([0, 0, height / 2]), model))
        linear = physics.table_damping * mass
        rotational = linear * (size[0] ** 2 + size[1] ** 2) / 12.0
        plant.AddJoint(PlanarJoint(name, plane, body.body_frame(),
                                   np.array([linear, linear, rotational])))
        names.append(name)
    return names, height


def add_gantry(plant: MultibodyPlant, config: PusherDriverConfig, fence_size: np.ndarray,
               fence_height: float, physics: BlockPhysics) -> None:
    """The x-y-z-yaw gantry and the fence on its spring-return slide (joints named in
    `hardware.pusher_driver`): q = (x, y, z, yaw) puts the fence's centre at (x, y, z)."""
    model = plant.AddModelInstance(config.model_name)
    parent = plant.world_frame()
    axes = {"gantry_x": [1, 0, 0], "gantry_y": [0, 1, 0], "gantry_z": [0, 0, 1]}
    for name in GANTRY_JOINTS:
        mass = config.carriage_mass
        body = plant.AddRigidBody(f"{name}_carriage", model,
                                  SpatialInertia.SolidBoxWithMass(mass, 0.2, 0.2, 0.2))
        if name in axes:
            joint = PrismaticJoint(name, parent, body.body_frame(), axes[name])
        else:
            joint = RevoluteJoint(name, parent, body.body_frame(), [0, 0, 1])
        limit = config.torque_limit if name == "gantry_yaw" else config.force_limit
        plant.AddJointActuator(name, plant.AddJoint(joint), limit)
        parent = body.body_frame()
    depth, width = fence_size
    fence = plant.AddRigidBody("fence", model, SpatialInertia.SolidBoxWithMass(
        config.fence_mass, depth, width, fence_height))
    # The return spring is the slide's PD actuator held at 0 (hardware.pusher_driver): SAP
    # integrates it implicitly, where a spring force element on so light a fence is
    # unstable at dt = 0.02.
    slide = plant.AddJoint(PrismaticJoint(SLIDE_JOINT, parent, fence.body_frame(), [0, 0, 1]))
    plant.AddJointActuator(SLIDE_JOINT, slide)
    box = Box(depth, width, fence_height)
    plant.RegisterCollisionGeometry(fence, RigidTransform(), box, "fence_collision",
                                    _proximity(physics, False, float(min(depth, width))))
    plant.RegisterVisualGeometry(fence, RigidTransform(), box, "fence_visual",
                                 np.array(FENCE_COLOR))


def add_table(plant: MultibodyPlant, instance: Instance, unit: float) -> None:
    """A visual table top under the workspace (the blocks' joints hold them up). It is
    transparent to cameras (an illustration role only): the AprilTag camera looks up
    through it at the tags under the blocks (thesis 3.6.3)."""
    lo, hi = instance.bounds * unit
    size = (hi - lo) * 1.2
    center = (hi + lo) / 2
    table = GeometryInstance(RigidTransform([center[0], center[1], -TABLE_THICKNESS / 2]),
                             Box(size[0], size[1], TABLE_THICKNESS), "table_visual")
    table.set_illustration_properties(IllustrationProperties())
    table.mutable_illustration_properties().AddProperty("phong", "diffuse", Rgba(*TABLE_COLOR))
    plant.RegisterVisualGeometry(plant.world_body(), table)


def build_rearrangement_station(scenario: RearrangementScenario, instance: Instance,
                                meshcat: Meshcat | None = None) -> RearrangementStation:
    """Builds the station Diagram of `scenario` for the objects of `instance`."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    unit = scenario.length_unit
    add_table(plant, instance, unit)
    blocks, height = add_blocks(plant, instance, scenario)
    fence_height = FENCE_HEIGHT_FRACTION * height
    add_gantry(plant, scenario.pusher_driver, instance.pusher_size * unit, fence_height,
               scenario.blocks)
    scenario.pusher_driver.prepare(plant)
    gantry = plant.GetModelInstanceByName(scenario.pusher_driver.model_name)
    plant.Finalize()
    ports = apply_pusher_driver_config(scenario.pusher_driver, builder, plant)
    builder.ExportInput(ports.position, f"{PUSHER_PORT_PREFIX}.position")
    builder.ExportOutput(ports.position_measured, f"{PUSHER_PORT_PREFIX}.position_measured")
    builder.ExportOutput(ports.deflection, f"{PUSHER_PORT_PREFIX}.deflection")
    tracked = scenario.pose_source.bodies or blocks
    if sorted(tracked) != sorted(blocks):
        raise ScenarioError("pose_source.bodies: the controller needs every block "
                            f"({blocks[0]} ... {blocks[-1]}); leave it empty")
    pose_source = add_observers(builder, plant, scene_graph, scenario.pose_source,
                                scenario.visualization, meshcat, bodies=blocks,
                                random_seed=scenario.random_seed)
    diagram = builder.Build()
    diagram.set_name("rearrangement_station")
    return RearrangementStation(diagram, plant, scene_graph, pose_source, blocks, height,
                                fence_height, unit, gantry)

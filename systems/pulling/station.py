"""The station: the world (MultibodyPlant + SceneGraph), the arm driver and the pose
source, wrapped in one Diagram whose exported port names are the contract a controller
connects to, whatever implementation of each device the scenario picks:

- input  `abb.position`; outputs `abb.position_measured`, `abb.state_estimated`,
- outputs `<body>.pose_measured` for each tracked body,
- outputs `body_poses` (true poses, for logging) and `query_object` (for visualizers).
"""

from __future__ import annotations

import dataclasses as dc

from pydrake.geometry import Meshcat, SceneGraph
from pydrake.multibody.parsing import ModelDirectives, Parser, ProcessModelDirectives
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import Diagram, DiagramBuilder

from hardware.arm_driver import ARM_PORT_PREFIX, apply_arm_driver_config
from hardware.pose_source import SimulatedOptiTrack
from systems.errors import ScenarioError
from systems.models import configure_parser
from systems.pulling.scenario import PullingScenario
from systems.pulling.support_pads import add_support_pads
from systems.world import add_observers


@dc.dataclass
class Station:
    """The station Diagram and handles to its parts (for initial conditions and logs)."""

    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: SceneGraph
    arm: ModelInstanceIndex
    pose_source: SimulatedOptiTrack
    # Names of the bodies whose poses the pose source measures.
    pose_source_bodies: list[str]


def build_world(
    scenario: PullingScenario, builder: DiagramBuilder
) -> tuple[MultibodyPlant, SceneGraph, ModelInstanceIndex]:
    """Adds the plant and scene graph of `scenario` to `builder`, finalized."""
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    parser = configure_parser(Parser(plant))
    try:
        ProcessModelDirectives(ModelDirectives(directives=scenario.directives), plant, parser)
    except Exception as e:  # noqa: BLE001 - Drake's parser raises RuntimeError.
        raise ScenarioError(f"directives: {' '.join(str(e).split())}") from None
    if not plant.HasModelInstanceNamed(scenario.arm_driver.model_name):
        raise ScenarioError(
            f"arm_driver.model_name: no model named '{scenario.arm_driver.model_name}' "
            "in the directives"
        )
    for config in scenario.support_pads:
        add_support_pads(plant, scene_graph, config, scenario.random_seed)
        # Lift the (free) body onto its pads, so that it starts resting on them.
        body = plant.GetBodyByName(config.body)
        X_WB = plant.GetDefaultFloatingBaseBodyPose(body)
        X_WB.set_translation(X_WB.translation() + [0.0, 0.0, config.protrusion])
        plant.SetDefaultFloatingBaseBodyPose(body, X_WB)
    scenario.arm_driver.prepare(plant)
    arm = plant.GetModelInstanceByName(scenario.arm_driver.model_name)
    plant.Finalize()
    return plant, scene_graph, arm


def build_station(scenario: PullingScenario, meshcat: Meshcat | None = None) -> Station:
    """Builds the station Diagram of `scenario`; draws it in `meshcat` if given."""
    builder = DiagramBuilder()
    plant, scene_graph, arm = build_world(scenario, builder)
    for i, name in enumerate(scenario.pose_source.bodies):
        if not plant.HasBodyNamed(name):
            raise ScenarioError(f"pose_source.bodies[{i}]: no body named '{name}' in the plant")
    arm_ports = apply_arm_driver_config(scenario.arm_driver, builder, plant)
    builder.ExportInput(arm_ports.position, f"{ARM_PORT_PREFIX}.position")
    builder.ExportOutput(arm_ports.position_measured, f"{ARM_PORT_PREFIX}.position_measured")
    builder.ExportOutput(arm_ports.state_estimated, f"{ARM_PORT_PREFIX}.state_estimated")
    pose_source = add_observers(builder, plant, scene_graph, scenario.pose_source,
                                scenario.visualization, meshcat,
                                random_seed=scenario.random_seed)
    diagram = builder.Build()
    diagram.set_name("station")
    return Station(
        diagram, plant, scene_graph, arm, pose_source, list(scenario.pose_source.bodies)
    )

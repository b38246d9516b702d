"""The closed-loop rearrangement Diagram: the station and the push controller, wired by
port name (the same names whichever pusher driver and pose source the scenario picks)."""

from __future__ import annotations

import dataclasses as dc

from pydrake.geometry import Meshcat
from pydrake.systems.framework import Context, Diagram, DiagramBuilder

from hardware.pusher_driver import PUSHER_PORT_PREFIX
from planning.rearrangement.instance import Instance
from systems.rearrangement.controller import PushRearrangementController
from systems.rearrangement.scenario import RearrangementScenario
from systems.rearrangement.station import RearrangementStation, build_rearrangement_station


@dc.dataclass
class RearrangementDiagram:
    """The Diagram and its parts."""

    diagram: Diagram
    station: RearrangementStation
    controller: PushRearrangementController
    instance: Instance

    def initialize(self, root: Context) -> None:
        """Puts the blocks at the instance's initial poses and the gantry where the
        controller starts it."""
        self.station.set_block_poses(root, self.instance.initial)
        q0 = self.controller.initial_position
        self.station.set_gantry_position(root, q0)
        interpolator = self.station.diagram.GetSubsystemByName("pusher.command_interpolator")
        interpolator.set_initial_position(interpolator.GetMyMutableContextFromRoot(root), q0)


def build_rearrangement_diagram(scenario: RearrangementScenario, instance: Instance,
                                meshcat: Meshcat | None = None) -> RearrangementDiagram:
    """The station of `scenario` for `instance`, with its controller connected."""
    builder = DiagramBuilder()
    built = build_rearrangement_station(scenario, instance, meshcat)
    station = builder.AddSystem(built.diagram)
    unit = scenario.length_unit
    # The fence starts above the workspace's lower-left corner.
    controller = builder.AddNamedSystem("controller", PushRearrangementController(
        instance, scenario.execution, built.blocks, built.block_height, built.fence_height,
        unit, instance.bounds[0] * unit))
    for name in built.blocks:
        port = f"{name}.pose_measured"
        builder.Connect(station.GetOutputPort(port), controller.GetInputPort(port))
    builder.Connect(station.GetOutputPort(f"{PUSHER_PORT_PREFIX}.deflection"),
                    controller.GetInputPort(f"{PUSHER_PORT_PREFIX}.deflection"))
    builder.Connect(controller.GetOutputPort(f"{PUSHER_PORT_PREFIX}.position"),
                    station.GetInputPort(f"{PUSHER_PORT_PREFIX}.position"))
    diagram = builder.Build()
    diagram.set_name("rearrangement")
    return RearrangementDiagram(diagram, built, controller, instance)

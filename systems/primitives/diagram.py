"""The closed-loop primitives Diagram: the station and the primitives controller, wired by
port name (the same names whichever finger driver and pose source the scenario picks), and
a log of the box's true state at the controller's period (for the run's metrics only)."""

from __future__ import annotations

import dataclasses as dc

from pydrake.geometry import Meshcat
from pydrake.systems.framework import Context, Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink

from hardware.finger_driver import FINGER_PORT_PREFIX
from systems.primitives.controller import PrimitivesController
from systems.primitives.scenario import BOX_BODY, PrimitivesScenario
from systems.primitives.station import PrimitivesStation, build_primitives_station


@dc.dataclass
class PrimitivesDiagram:
    """The Diagram and its parts."""

    diagram: Diagram
    station: PrimitivesStation
    controller: PrimitivesController
    box_log: VectorLogSink  # the box's true [q (7); v (6)] at the controller's period

    def initialize(self, root: Context, scenario: PrimitivesScenario) -> None:
        """The box and the finger at their initial poses, at rest."""
        self.station.set_initial_state(root, scenario)


def build_primitives_diagram(scenario: PrimitivesScenario, meshcat: Meshcat | None = None
                             ) -> PrimitivesDiagram:
    """The station of `scenario` with its controller connected."""
    builder = DiagramBuilder()
    built = build_primitives_station(scenario, meshcat)
    station = builder.AddSystem(built.diagram)
    controller = builder.AddNamedSystem("controller", PrimitivesController(scenario))
    for port in (f"{BOX_BODY}.pose_measured", f"{FINGER_PORT_PREFIX}.position_measured"):
        builder.Connect(station.GetOutputPort(port), controller.GetInputPort(port))
    builder.Connect(controller.GetOutputPort(f"{FINGER_PORT_PREFIX}.position"),
                    station.GetInputPort(f"{FINGER_PORT_PREFIX}.position"))
    box_log = LogVectorOutput(station.GetOutputPort(f"{BOX_BODY}.state"), builder,
                              publish_period=scenario.controller_period)
    diagram = builder.Build()
    diagram.set_name("primitives")
    return PrimitivesDiagram(diagram, built, controller, box_log)

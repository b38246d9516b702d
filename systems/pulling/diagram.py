"""The Diagram of a pulling scenario: the station, and a controller that connects only to
the station's contract ports (so the same controller drives the simulated or real arm).

    PullController --X_WE_desired--> DifferentialInverseKinematicsIntegrator
        --joint_positions--> station `abb.position`
    station `<body>.pose_measured`, `abb.position_measured` --> PullController
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.multibody.inverse_kinematics import (
    DifferentialInverseKinematicsIntegrator,
    DifferentialInverseKinematicsParameters,
)
from pydrake.multibody.parsing import ModelDirectives, Parser, ProcessModelDirectives
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Context, Diagram, DiagramBuilder

from planning.pulling.planner import ContactModel
from systems.errors import ScenarioError
from systems.models import configure_parser
from systems.pulling.controller import (
    PathPlanner,
    PullController,
    StraightPull,
    check_finger_motion,
    straight_path,
)
from systems.pulling.planned_pull import (
    PlannedPull,
    check_planned_pull,
    fit_contact_models,
    footprint_polygon,
    planned_path,
)
from systems.pulling.scenario import PullingScenario
from systems.pulling.station import Station, build_station
from systems.pulling.support_pads import bottom_face

TIP_FRAME = "finger_tip"
IK_PERIOD = 0.005


@dc.dataclass
class PullingDiagram:
    """The built Diagram and handles to its parts."""

    diagram: Diagram
    station: Station
    controller: PullController
    ik: DifferentialInverseKinematicsIntegrator
    controller_plant: MultibodyPlant
    # The planner's contact models (one per candidate hole) of a planned pull, else None.
    contact_models: list[ContactModel] | None = None

    def initialize(self, root: Context) -> None:
        """Starts the IK integrator and the driver at the arm's initial configuration."""
        plant = self.station.plant
        q0 = plant.GetPositions(plant.GetMyContextFromRoot(root), self.station.arm)
        self.ik.SetPositions(self.ik.GetMyMutableContextFromRoot(root), q0)
        interpolator = self.station.diagram.GetSubsystemByName("abb.command_interpolator")
        interpolator.set_initial_position(
            interpolator.GetMyMutableContextFromRoot(root), q0
        )


def build_controller_plant(scenario: PullingScenario) -> MultibodyPlant:
    """An arm-only plant for kinematics: the arm's model and its weld to the world, taken
    from the scenario's directives (a controller never sees the world's other bodies)."""
    name = scenario.arm_driver.model_name
    mine = [
        d for d in scenario.directives
        if (d.add_model is not None and d.add_model.name == name)
        or (d.add_weld is not None and d.add_weld.child.startswith(f"{name}::"))
    ]
    plant = MultibodyPlant(time_step=0.0)
    ProcessModelDirectives(ModelDirectives(directives=mine), plant, configure_parser(Parser(plant)))
    plant.Finalize()
    return plant


def hole_in_body(station: Station, body_name: str, hole: str) -> np.ndarray:
    """p_BH, the hole frame's origin in the body frame (known object geometry)."""
    plant = station.plant
    body = plant.GetBodyByName(body_name)
    if not plant.HasFrameNamed(hole, body.model_instance()):
        raise ScenarioError(f"task.hole: the model of '{body_name}' has no frame named '{hole}'")
    frame = plant.GetFrameByName(hole, body.model_instance())
    context = plant.CreateDefaultContext()
    return frame.CalcPose(context, body.body_frame()).translation()


def planned_pull_models(task: PlannedPull, station: Station) -> list[ContactModel]:
    """The planner's contact models of `task`'s body and holes (the slow part: bounds at
    every hole); reuse them for runs of the same body and task settings."""
    lower, upper, _ = bottom_face(station.plant, station.scene_graph, task.body)
    cop = station.plant.GetBodyByName(task.body).default_com()[:2]
    holes = [hole_in_body(station, task.body, h) for h in task.holes]
    return fit_contact_models(task, footprint_polygon(lower, upper), holes, cop)


def make_path_planner(
    scenario: PullingScenario, station: Station, models: list[ContactModel] | None = None
) -> PathPlanner:
    """The path planner of the scenario's task (`models`: precomputed contact models of
    a planned pull)."""
    task = scenario.task
    if isinstance(task, StraightPull):
        return straight_path(task, hole_in_body(station, task.body, task.hole))
    if isinstance(task, PlannedPull):
        holes = [hole_in_body(station, task.body, h) for h in task.holes]
        return planned_path(task, models, holes)
    raise ScenarioError(f"task: no path planner for {type(task).__name__}")


def build_pulling_diagram(
    scenario: PullingScenario, meshcat: Meshcat | None = None,
    contact_models: list[ContactModel] | None = None,
) -> PullingDiagram:
    """Builds station, differential IK and pulling controller for `scenario`
    (`contact_models`: see `make_path_planner`)."""
    task = scenario.task
    try:
        check_finger_motion(task)
        if isinstance(task, PlannedPull):
            check_planned_pull(task)
    except ValueError as e:
        raise ScenarioError(str(e)) from None
    if task.body not in scenario.pose_source.bodies:
        raise ScenarioError(f"task.body: '{task.body}' is not tracked by the pose source")
    builder = DiagramBuilder()
    station = build_station(scenario, meshcat)
    builder.AddSystem(station.diagram)
    robot = build_controller_plant(scenario)
    params = DifferentialInverseKinematicsParameters(robot.num_positions(), robot.num_velocities())
    params.set_joint_position_limits(
        (robot.GetPositionLowerLimits(), robot.GetPositionUpperLimits())
    )
    v_max = robot.GetVelocityUpperLimits()
    params.set_joint_velocity_limits((-v_max, v_max))
    tip = robot.GetFrameByName(TIP_FRAME)
    ik = builder.AddNamedSystem(
        "differential_ik",
        DifferentialInverseKinematicsIntegrator(robot, robot.world_frame(), tip, IK_PERIOD, params),
    )
    if isinstance(task, PlannedPull) and contact_models is None:
        contact_models = planned_pull_models(task, station)
    controller = builder.AddNamedSystem(
        "pull_controller",
        PullController(task, make_path_planner(scenario, station, contact_models), robot,
                       TIP_FRAME),
    )
    builder.Connect(
        station.diagram.GetOutputPort(f"{task.body}.pose_measured"),
        controller.GetInputPort("pose_measured"),
    )
    builder.Connect(
        station.diagram.GetOutputPort("abb.position_measured"),
        controller.GetInputPort("abb.position_measured"),
    )
    builder.Connect(controller.GetOutputPort("X_WE_desired"), ik.GetInputPort("X_AE_desired"))
    builder.Connect(
        ik.GetOutputPort("joint_positions"), station.diagram.GetInputPort("abb.position")
    )
    diagram = builder.Build()
    diagram.set_name(scenario.name or "pulling")
    return PullingDiagram(diagram, station, controller, ik, robot, contact_models)

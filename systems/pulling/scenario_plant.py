"""Checks of a pulling scenario against its models, at load time (before any planning or
simulation): the names it uses exist (the arm's model, tracked bodies, holes, bodies with
pads), the pulled body rests on a table, and the task can happen there (a straight pull
ends on the table; a planned pull starts with a hole in its workspace). Each failure is a
ScenarioError `file:line: field: expected ..., got ...`."""

from __future__ import annotations

import math

import numpy as np
from pydrake.geometry import Box, SceneGraph
from pydrake.multibody.parsing import ModelDirectives, Parser, ProcessModelDirectives
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import DiagramBuilder

from systems.errors import ScenarioError
from systems.models import configure_parser
from systems.pulling.controller import StraightPull
from systems.pulling.planned_pull import PlannedPull
from systems.pulling.scenario import PullingScenario
from systems.pulling.support_pads import bottom_face, pad_centres
from systems.scenario_files import FieldLocator

# How far the pulled body's bottom may be from the table top it rests on, metres.
RESTING_TOLERANCE = 0.005


def check_against_plant(scenario: PullingScenario, locator: FieldLocator) -> None:
    """Builds the scenario's plant and checks the names and placements (see the module)."""
    plant, scene_graph = _plant(scenario, locator)
    arm = scenario.arm_driver.model_name
    if not plant.HasModelInstanceNamed(arm):
        raise locator.error("arm_driver.model_name", f"expected a model of the directives, "
                            f"got '{arm}'")
    for i, name in enumerate(scenario.pose_source.bodies):
        if not plant.HasBodyNamed(name):
            raise locator.error(f"pose_source.bodies[{i}]", f"expected a body of the plant, "
                                f"got '{name}'")
    for i, pads in enumerate(scenario.support_pads):
        _check_pads(plant, scene_graph, pads, f"support_pads[{i}]", locator)
    task = scenario.task
    if not plant.HasBodyNamed(task.body):
        raise locator.error("task.body", f"expected a body of the plant, got '{task.body}'")
    if task.body not in scenario.pose_source.bodies:
        raise locator.error("task.body", f"expected a body tracked by pose_source.bodies "
                            f"{scenario.pose_source.bodies}, got '{task.body}'")
    body = plant.GetBodyByName(task.body)
    if not body.is_floating_base_body():
        raise locator.error("task.body", f"expected a free body (one with a "
                            f"default_free_body_pose), got '{task.body}'")
    holes = [task.hole] if isinstance(task, StraightPull) else list(task.holes)
    fields = ["task.hole"] if isinstance(task, StraightPull) else [
        f"task.holes[{i}]" for i in range(len(holes))]
    p_BH = []
    for field, hole in zip(fields, holes, strict=True):
        if not plant.HasFrameNamed(hole, body.model_instance()):
            raise locator.error(field, f"expected a frame of the model of '{task.body}', got "
                                f"'{hole}'")
        frame = plant.GetFrameByName(hole, body.model_instance())
        p_BH.append(frame.CalcPose(plant.CreateDefaultContext(), body.body_frame()).translation())
    X_WB = plant.GetDefaultFloatingBaseBodyPose(body)
    pose_field = _pose_field(scenario, task.body)
    table = _table_under(plant, scene_graph, body, X_WB)
    where = f"({', '.join(f'{v:.3f}' for v in X_WB.translation())})"
    if table is None:
        raise locator.error(pose_field, f"expected '{task.body}' resting on a table (the top "
                            f"of a fixed box), got it at {where}")
    lower, upper = table
    if isinstance(task, StraightPull):
        start = (X_WB @ p_BH[0])[:2]
        angle = math.radians(task.direction_deg)
        end = start + task.distance * np.array([math.cos(angle), math.sin(angle)])
        if not (np.all(lower <= end) and np.all(end <= upper)):
            raise locator.error("task.distance", f"expected a pull that ends on the table, got "
                                f"{task.distance} m, which takes the hole to "
                                f"({end[0]:.3f}, {end[1]:.3f})")
    if isinstance(task, PlannedPull):
        x_min, x_max, y_min, y_max = task.workspace
        starts = [(X_WB @ p)[:2] for p in p_BH]
        if not any(x_min <= x <= x_max and y_min <= y <= y_max for x, y in starts):
            raise locator.error(pose_field, f"expected a start with a hole inside "
                                f"task.workspace {task.workspace}, got '{task.body}' at {where}")


def _plant(scenario: PullingScenario, locator: FieldLocator
           ) -> tuple[MultibodyPlant, SceneGraph]:
    builder = DiagramBuilder()
    try:
        plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    except Exception as e:  # noqa: BLE001 - Drake rejects a config value (RuntimeError).
        raise locator.error("plant_config", _one_line(e)) from None
    try:
        ProcessModelDirectives(ModelDirectives(directives=scenario.directives), plant,
                               configure_parser(Parser(plant)))
        plant.Finalize()
    except Exception as e:  # noqa: BLE001 - Drake's parser raises RuntimeError.
        raise locator.error("directives", _one_line(e)) from None
    return plant, scene_graph


def _one_line(e: Exception) -> str:
    return " ".join(str(e).split())


def _check_pads(plant: MultibodyPlant, scene_graph: SceneGraph, pads, field: str,
                locator: FieldLocator) -> None:
    if not plant.HasBodyNamed(pads.body):
        raise locator.error(f"{field}.body", f"expected a body of the plant, got '{pads.body}'")
    try:
        lower, upper, _ = bottom_face(plant, scene_graph, pads.body)
        com = plant.GetBodyByName(pads.body).default_com()[:2]
        pad_centres(pads, lower, upper, com)
    except ScenarioError as e:
        message = str(e)
        name, _, rest = message.partition(": ")
        sub = name.removeprefix("support_pads")
        raise locator.error(f"{field}{sub}", rest) from None


def _pose_field(scenario: PullingScenario, body: str) -> str:
    for i, directive in enumerate(scenario.directives):
        if directive.add_model is not None and body in directive.add_model.default_free_body_pose:
            return f"directives[{i}].add_model.default_free_body_pose.{body}"
    return "directives"


def _table_under(plant: MultibodyPlant, scene_graph: SceneGraph, body, X_WB
                 ) -> tuple[np.ndarray, np.ndarray] | None:
    """(lower, upper) xy corners of the top of the fixed box the body rests on, or None."""
    inspector = scene_graph.model_inspector()
    context = plant.CreateDefaultContext()
    try:
        bottom = X_WB.translation()[2] + bottom_face(plant, scene_graph, body.name())[2]
    except ScenarioError:  # no collision boxes: its origin must be over the table
        bottom = X_WB.translation()[2]
    xy = X_WB.translation()[:2]
    best = None
    for support in (plant.get_body(BodyIndex(i)) for i in range(plant.num_bodies())):
        if support.index() == body.index() or not plant.IsAnchored(support):
            continue
        X_WS = plant.EvalBodyPoseInWorld(context, support)
        for geometry in plant.GetCollisionGeometriesForBody(support):
            shape = inspector.GetShape(geometry)
            if not isinstance(shape, Box):
                continue
            half = np.array([shape.width(), shape.depth(), shape.height()]) / 2
            X_WG = X_WS @ inspector.GetPoseInFrame(geometry)
            signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).T.reshape(-1, 3)
            corners = np.array([X_WG @ (s * half) for s in signs])
            lower, upper = corners[:, :2].min(axis=0), corners[:, :2].max(axis=0)
            top = corners[:, 2].max()
            if np.all(lower <= xy) and np.all(xy <= upper) and \
                    abs(bottom - top) <= RESTING_TOLERANCE and (best is None or top > best[0]):
                best = (top, lower, upper)
    return None if best is None else (best[1], best[2])

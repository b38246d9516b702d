"""Pulling scenario files (thesis chapter 2): the station, the task and the run.

In the style of Drake's `examples/hardware_sim` and the manipulation course's station, a
scenario is built from Drake's own config structs. A scenario may name a `base` file,
whose fields it overrides (nested structs merge field by field; lists are replaced).
Loading, `base:` chains and checks are shared (`systems.scenario_files`).
"""


import dataclasses as dc
from pathlib import Path

from pydrake.common.schema import Transform
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import ModelDirective
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig
from pydrake.visualization import VisualizationConfig

from hardware.arm_driver import ArmDriverConfig, SimAbbDriver
from hardware.pose_source import PoseSourceConfig, SimOptiTrack
from planning.value_checks import POSITIVE, SEED
from systems.errors import ScenarioError
from systems.pulling.controller import StraightPull
from systems.pulling.planned_pull import PlannedPull
from systems.pulling.support_pads import SupportPads
from systems.scenario_files import FieldLocator, load_chain, resolve_directive_files

TaskConfig = StraightPull | PlannedPull
"""The tasks a scenario can run: `task: !StraightPull {...}` or `task: !PlannedPull {...}`
(untagged: a StraightPull)."""


@dc.dataclass
class PullingScenario:
    """Everything needed to build and run one station simulation."""

    # A scenario file whose fields this one overrides, relative to this file; empty for
    # none.
    base: str = ""
    # Name of the scenario, used in the run folder's name; the file's stem if empty.
    name: str = ""
    # The models and their initial poses, as Drake model directives (`add_model` with
    # `default_free_body_pose` and `default_joint_positions`, `add_weld`, ...). Files are
    # `package://primitives/...` URLs or paths relative to the scenario file.
    directives: list[ModelDirective] = dc.field(default_factory=list)
    # Seed of every stochastic device (pose-source noise, support pads, ...) that does not
    # set its own `seed`.
    random_seed: int = 0
    # The MultibodyPlant's time step and contact model.
    plant_config: MultibodyPlantConfig = dc.field(
        default_factory=lambda: MultibodyPlantConfig(
            time_step=0.002,
            contact_model="hydroelastic_with_fallback",
            discrete_contact_approximation="sap",
        )
    )
    # The arm driver: how `abb.position` commands reach the arm.
    arm_driver: ArmDriverConfig = dc.field(default_factory=SimAbbDriver)
    # The pose source: how `<body>.pose_measured` is produced.
    pose_source: PoseSourceConfig = dc.field(default_factory=SimOptiTrack)
    # What the controller does.
    task: TaskConfig = dc.field(default_factory=StraightPull)
    # Pads that make a body bear on the table at a few random places (its true pressure
    # distribution); empty: bodies lie on their own collision geometry.
    support_pads: list[SupportPads] = dc.field(default_factory=list)
    # Simulated seconds to run at most; the run also ends 0.5 s after the task is done.
    simulation_duration: float = 20.0
    # The simulator's integrator settings (the plant is discrete, so these rarely matter).
    simulator_config: SimulatorConfig = dc.field(
        default_factory=lambda: SimulatorConfig(target_realtime_rate=0.0)
    )
    # Meshcat visualization: what to draw, and how often.
    visualization: VisualizationConfig = dc.field(default_factory=VisualizationConfig)

    __checks__ = {"random_seed": SEED, "simulation_duration": POSITIVE}


def load_scenario(path: str | Path) -> PullingScenario:
    """Loads `path` (and its chain of `base` files) into a checked PullingScenario."""
    return read_scenario(path)[0]


def read_scenario(path: str | Path) -> tuple[PullingScenario, FieldLocator]:
    """The checked scenario of `path` and where each of its fields was written."""
    path = Path(path)
    scenario, locator = load_chain(path, PullingScenario)
    if not scenario.name:
        scenario.name = path.stem
    resolve_directive_files(scenario.directives, locator)
    check_scenario(scenario, locator)
    return scenario, locator


def check_scenario(scenario: PullingScenario, locator: FieldLocator) -> None:
    """The checks of several fields together and of the names and placements that need the
    models (holes, bodies, the body on the table, in the workspace); raises ScenarioError
    `file:line: field: ...`. Builds the plant (about 0.2 s), never the planner's bounds."""
    from systems.pulling.controller import check_finger_motion
    from systems.pulling.planned_pull import check_planned_pull
    from systems.pulling.scenario_plant import check_against_plant

    task = scenario.task
    try:
        check_finger_motion(task)
        if isinstance(task, PlannedPull):
            check_planned_pull(task)
    except ValueError as e:
        raise locator.error_from(str(e)) from None
    check_against_plant(scenario, locator)


def set_free_body_pose(scenario: PullingScenario, body: str, x: float, y: float,
                       yaw: float) -> None:
    """Moves the initial pose of free `body` in the table plane (keeps its height): for
    scripts and benchmarks that vary a scenario's start."""
    for directive in scenario.directives:
        poses = directive.add_model.default_free_body_pose if directive.add_model else {}
        if body in poses:
            z = float(poses[body].GetDeterministicValue().translation()[2])
            poses[body] = Transform(RigidTransform(RollPitchYaw(0.0, 0.0, yaw), [x, y, z]))
            directive.add_model.default_free_body_pose = poses  # the property is a copy
            return
    raise ScenarioError(f"directives: no default_free_body_pose for '{body}'")

"""Scenario files: YAML that a user edits, loaded into typed dataclasses.

In the style of Drake's `examples/hardware_sim` and the manipulation course's station, a
scenario is built from Drake's own config structs. A scenario may name a `base` file,
whose fields it overrides (nested structs merge field by field; lists are replaced).
Every mistake becomes a `ScenarioError` whose message is one line naming the file, the
line, the field and what was expected.
"""


import dataclasses as dc
from pathlib import Path

import yaml
from pydrake.common.schema import Transform
from pydrake.common.yaml import yaml_dump_typed
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import ModelDirective, PackageMap
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig
from pydrake.visualization import VisualizationConfig

from hardware.arm_driver import ArmDriverConfig, SimAbbDriver
from hardware.pose_source import PoseSourceConfig, SimOptiTrack
from systems.errors import ScenarioError
from systems.models import PACKAGE_NAME, models_dir
from systems.planned_pull import PlannedPull
from systems.pull_controller import StraightPull
from systems.support import SupportPads
from systems.yaml_schema import load_checked, read_checked

SCENARIOS_DIR = Path(__file__).resolve().parent.parent / "scenarios"
DEFAULT_SCENARIO = SCENARIOS_DIR / "default.yaml"

TaskConfig = StraightPull | PlannedPull
"""The tasks a scenario can run: `task: !StraightPull {...}` or `task: !PlannedPull {...}`
(untagged: a StraightPull)."""


@dc.dataclass
class Scenario:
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


def load_scenario(path: str | Path) -> Scenario:
    """Loads `path` (and its chain of `base` files) into a checked Scenario."""
    path = Path(path)
    scenario = load_chain(path.resolve(), Scenario)
    if not scenario.name:
        scenario.name = path.stem
    _resolve_model_files(scenario, path)
    return scenario


def dump_scenario(scenario) -> str:
    """The fully resolved scenario (a Scenario or RearrangementScenario) as YAML, what a run
    folder stores: every field is merged in already, so it names no base file."""
    return yaml_dump_typed(dc.replace(scenario, base=""))


def load_chain(path: Path, cls: type, seen: tuple[Path, ...] = ()):
    """Loads scenario dataclass `cls` from `path`, over the values of its `base` file (and
    that file's base, ...); `base` keeps the name given in `path`."""
    if path in seen:
        raise ScenarioError(f"{path}: base: the chain of base files loops back to this file")
    node = read_checked(path, cls, ScenarioError, "scenario file", allow_empty=True)
    base = _base_of(node)
    defaults = cls()
    if base:
        base_path = (path.parent / base).resolve()
        if not base_path.is_file():
            raise ScenarioError(f"{path}: base: no such scenario file '{base}'")
        defaults = load_chain(base_path, cls, (*seen, path))
    scenario = load_checked(path, node, cls, ScenarioError, defaults)
    scenario.base = base
    return scenario


class _TagBlindLoader(yaml.SafeLoader):
    """A safe loader that reads `!Tag` nodes (Drake's variant tags) as plain values."""


_TagBlindLoader.add_multi_constructor(
    "!", lambda loader, suffix, node: loader.construct_mapping(node)
    if isinstance(node, yaml.MappingNode) else None)


def has_field(path: Path, field: str, seen: tuple[Path, ...] = ()) -> bool:
    """Whether the scenario file `path` or its chain of base files sets top-level `field`
    (how `primitives run` tells a rearrangement scenario, which has `problem`, apart)."""
    path = path.resolve()
    try:
        data = yaml.load(path.read_text(), Loader=_TagBlindLoader)  # noqa: S506 - safe
    except (OSError, yaml.YAMLError):
        return False  # the loader reports the file's problem
    if not isinstance(data, dict) or path in seen:
        return False
    if field in data:
        return True
    base = data.get("base")
    return isinstance(base, str) and bool(base) and has_field(path.parent / base, field,
                                                              (*seen, path))


def _base_of(node: yaml.Node | None) -> str:
    if node is None:
        return ""
    for key, value in node.value:
        if key.value == "base":
            return value.value
    return ""


def _resolve_model_files(scenario: Scenario, path: Path) -> None:
    """Checks that every model file exists; makes relative paths absolute."""
    package_map = PackageMap.MakeEmpty()  # drake_models would need the network.
    package_map.Add(PACKAGE_NAME, str(models_dir()))
    for i, directive in enumerate(scenario.directives):
        for kind in ("add_model", "add_directives"):
            item = getattr(directive, kind)
            if item is None:
                continue
            field = f"directives[{i}].{kind}.file"
            item.file = _resolve_file(item.file, path, package_map, field)


def _resolve_file(url: str, path: Path, package_map: PackageMap, field: str) -> str:
    if url.startswith("package://"):
        package, _, rest = url[len("package://"):].partition("/")
        if not package_map.Contains(package):
            raise ScenarioError(
                f"{path}: {field}: unknown package '{package}' in '{url}'; "
                f"expected package://{PACKAGE_NAME}/..."
            )
        resolved = Path(package_map.GetPath(package)) / rest
    elif url.startswith("file://"):
        resolved = Path(url[len("file://"):])
    else:
        resolved = (path.parent / url).resolve()
        url = f"file://{resolved}"
    if not resolved.is_file():
        raise ScenarioError(f"{path}: {field}: no such model file '{url}'")
    return url


def set_free_body_pose(scenario: Scenario, body: str, x: float, y: float, yaw: float) -> None:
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

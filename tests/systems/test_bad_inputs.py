"""Every input is checked when it is loaded, before a run folder exists (issue points 3 and
7): a bad value exits with code 2 and one line `file:line: field: expected ..., got ...`,
never a traceback, a Drake assertion, a run folder left behind or exit 0.

A property test mutates one field of every shipped scenario, problem and scene file into a
wrong type, NaN, infinity, a negative or zero value, or an unknown name; which mutations are
invalid for which field comes from the same constraint table the loader uses
(`yaml_schema.field_checks`). A hand-written list of hostile inputs pins the exact field."""

import dataclasses as dc
import math
import re
import tempfile
import typing
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planning.rearrangement.problem import Problem
from systems.cli import main
from systems.contact_modes.scene_files import ModesScene, load_scene, scene_rows
from systems.paths import SCENARIOS_DIR
from systems.primitives.problem2d_files import Problem2DFile
from systems.primitives.scenario import PrimitivesScenario
from systems.primitives.scenario2d import Execute2DScenario
from systems.primitives.scene_files import PrimitivesScene
from systems.pulling.scenario import PullingScenario
from systems.rearrangement.scenario import RearrangementScenario
from systems.scenario_files import dump_scenario, has_field
from systems.yaml_schema import field_checks, schema_fields

SCENARIOS = sorted(SCENARIOS_DIR.glob("*.yaml"))
PROBLEMS = sorted((SCENARIOS_DIR / "rearrangement").glob("*.yaml"))
SCENES = sorted((SCENARIOS_DIR / "contact_modes").glob("*.yaml"))
# Chapter 5: run scenarios (with `primitive_task:`) and the `primitives amp` scenes.
PRIMITIVE_RUNS = sorted(p for p in (SCENARIOS_DIR / "primitives").glob("*.yaml")
                        if has_field(p, "primitive_task"))
AMP_SCENES = sorted(p for p in (SCENARIOS_DIR / "primitives").glob("*.yaml")
                    if not has_field(p, "primitive_task"))
PROBLEMS_2D = sorted(p for p in (SCENARIOS_DIR / "primitives2d").glob("*.yaml")
                     if not has_field(p, "plan2d"))
# 2D plans executed in Drake (`plan2d:`, systems.primitives.scenario2d).
RUNS_2D = sorted(p for p in (SCENARIOS_DIR / "primitives2d").glob("*.yaml")
                 if has_field(p, "plan2d"))
LINE = re.compile(r"^error: \S+:\d+: ")  # error: file:line: ...


def _argv(kind: str, path: Path, out: Path) -> list[str]:
    if kind == "scenario":
        return ["run", str(path), "--no-replay", "--quiet", "--output-dir", str(out),
                "--duration", "0.01"]
    if kind == "problem":
        return ["rearrange", str(path), "--time-limit", "0.5"]
    if kind == "problem2d":
        return ["plan2d", str(path), "--time-limit", "0.5"]
    if kind == "amp-scene":
        return ["amp", str(path), "--target", "-1", "0", "0", "0", "0", "0"]
    return ["modes", str(path)]


def _bad(capsys, argv: list[str], out: Path, field: str, located: bool = True) -> str:
    """Runs `argv`; checks exit 2, one line naming `field` (and file:line), no traceback,
    nothing under `out`. Returns the line."""
    capsys.readouterr()
    code = main(argv)
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2, (code, err)
    assert len(lines) == 1, err
    assert "Traceback" not in err and "Failure at" not in err, err
    assert field in lines[0], (field, err)
    if located:
        assert LINE.match(lines[0]), err
    assert not out.exists() or not any(out.iterdir()), list(out.iterdir())
    return lines[0]


# --- Hand-written hostile inputs -----------------------------------------------------------

STRAIGHT = SCENARIOS_DIR / "straight_pull.yaml"
DEFAULT = SCENARIOS_DIR / "default.yaml"
SORTING = SCENARIOS_DIR / "sorting-32.yaml"

HOSTILE_SCENARIOS = [
    # (base, text, the field named)
    (STRAIGHT, "simulation_duration: .nan\n", "simulation_duration"),
    (STRAIGHT, "simulation_duration: -1\n", "simulation_duration"),
    (STRAIGHT, "plant_config: {time_step: -0.001}\n", "plant_config.time_step"),
    (STRAIGHT, "plant_config: {penetration_allowance: 0}\n", "plant_config.penetration_allowance"),
    (STRAIGHT, "plant_config: {contact_model: bogus}\n", "plant_config.contact_model"),
    (STRAIGHT, "pose_source: {rate_hz: 0}\n", "pose_source.rate_hz"),
    (STRAIGHT, "pose_source: {latency: -0.01}\n", "pose_source.latency"),
    (STRAIGHT, "pose_source: {dropout_probability: 1.0}\n", "pose_source.dropout_probability"),
    (STRAIGHT, "pose_source: {seed: -1}\n", "pose_source.seed"),
    (STRAIGHT, "pose_source: {bodies: [nope]}\n", "pose_source.bodies[0]"),
    (STRAIGHT, "arm_driver: {kp: .nan}\n", "arm_driver.kp"),
    (STRAIGHT, "arm_driver: {command_period: 0}\n", "arm_driver.command_period"),
    (STRAIGHT, "arm_driver: {model_name: nope}\n", "arm_driver.model_name"),
    (STRAIGHT, "task: {hole: hole_99}\n", "task.hole"),
    (STRAIGHT, "task: {distance: .inf}\n", "task.distance"),
    (STRAIGHT, "task: {distance: 2.0}\n", "task.distance"),  # pulls the body off the table
    (STRAIGHT, "task: {direction_deg: .nan}\n", "task.direction_deg"),
    (STRAIGHT, "task: {contact_height: 0.5}\n", "task.contact_height"),
    (STRAIGHT, "support_pads: [{body: rectangle, count: 4, seed: -3}]\n", "support_pads[0].seed"),
    (STRAIGHT, "support_pads: [{body: nope}]\n", "support_pads[0].body"),
    (STRAIGHT, "support_pads: [{body: rectangle, size: 0.5}]\n", "support_pads[0].size"),
    (STRAIGHT, "visualization: {publish_period: 0}\n", "visualization.publish_period"),
    (STRAIGHT, "simulator_config: {max_step_size: 0}\n", "simulator_config.max_step_size"),
    (STRAIGHT, "random_seed: -1\n", "random_seed"),
    (STRAIGHT, "base: [a, b]\n", "base"),
    (STRAIGHT, "directives:\n- add_model:\n    name: rectangle\n    file: "
     "package://primitives/rectangle/acrylic_rectangle.sdf\n    default_free_body_pose:\n"
     "      rectangle: {translation: [0.5, 0.05]}\n", "translation"),
    (DEFAULT, "task: {holes: [hole_0, bogus]}\n", "task.holes[1]"),
    (DEFAULT, "task: {workspace: [0.7, 0.39, -0.076, 0.35]}\n", "task.workspace"),
    (DEFAULT, "task: {goal: [5, 5, 0]}\n", "task.goal"),
    (DEFAULT, "task: {iterations: -5}\n", "task.iterations"),
    (DEFAULT, "task: {grid_step: .inf}\n", "task.grid_step"),
    (SORTING, "trial: -1\n", "trial"),
    (SORTING, "blocks: {height: -1}\n", "blocks.height"),
    (SORTING, "blocks: {friction: -1}\n", "blocks.friction"),
    (SORTING, "execution: {max_retries: -1}\n", "execution.max_retries"),
    (SORTING, "execution: {method: bogus}\n", "execution.method"),
    (SORTING, "pusher_driver: {force_limit: .nan}\n", "pusher_driver.force_limit"),
    (SORTING, "pose_source: {bodies: [foo]}\n", "pose_source.bodies"),
    (SORTING, "problem: nope\n", "problem"),
]


@pytest.mark.parametrize("base, text, field", HOSTILE_SCENARIOS,
                         ids=[f"{b.stem}-{f}-{i}" for i, (b, _, f) in
                              enumerate(HOSTILE_SCENARIOS)])
def test_hostile_scenario(tmp_path, capsys, base, text, field):
    path = tmp_path / "bad.yaml"
    path.write_text(f"base: {base}\n{text}" if not text.startswith("base:") else text)
    _bad(capsys, _argv("scenario", path, tmp_path / "runs"), tmp_path / "runs", field)


def _problem(tmp_path: Path, edit) -> Path:
    data = yaml.safe_load((SCENARIOS_DIR / "rearrangement" / "singulate.yaml").read_text())
    edit(data)
    path = tmp_path / "problem.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _two_blocks(poses):
    def edit(d):
        d["objects"][0].update(count=2, poses=poses)
        d["goals"] = [{"kind": "euclidean", "object_class": "block", "goals": [[0, 0, 0]]}]
    return edit


HOSTILE_PROBLEMS = [
    (lambda d: d["workspace"].update(size=[0, 40]), "workspace.size[0]"),
    (lambda d: d["workspace"].update(center=[math.nan, 0]), "workspace.center[0]"),
    (lambda d: d["objects"][0].update(count=60), "goals[1].goals"),
    (lambda d: d["goals"][1].update(goals=[[9, 9, 0]]) or d["objects"][0].update(count=60),
     "objects"),  # packing factor 0.74: rejected before any sampling
    (lambda d: d["goals"][0].update(goals=[[100, 0, 0]]), "goals[0].goals[0]"),
    (lambda d: d["planner"].update(time_limit=math.inf), "planner.time_limit"),
    (lambda d: d["initial"].update(seed=-1), "initial.seed"),
    (lambda d: d["goals"][0].update(object_class="ghost"), "goals[0].object_class"),
    (lambda d: d["objects"][0].update(size=[50, 4]), "objects[0].size"),
    (_two_blocks([[0, 0, 0], [1, 0, 0]]), "objects[0].poses[1]"),  # overlapping
    (_two_blocks([[0, 0, 0], [100, 0, 0]]), "objects[0].poses[1]"),  # outside
]


@pytest.mark.parametrize("edit, field", HOSTILE_PROBLEMS,
                         ids=[f"{f}-{i}" for i, (_, f) in enumerate(HOSTILE_PROBLEMS)])
def test_hostile_problem(tmp_path, capsys, edit, field):
    path = _problem(tmp_path, edit)
    _bad(capsys, _argv("problem", path, tmp_path / "runs"), tmp_path / "runs", field)


HOSTILE_SCENES = [
    ("tangent_planes: -1\ncontacts:\n- {point: [0, 0, 0], normal: [0, 0, 1]}\n",
     "tangent_planes"),
    ("dimension: 4\ncontacts:\n- {point: [0, 0, 0], normal: [0, 0, 1]}\n", "dimension"),
    ("dimension: 2\ncontacts:\n- {point: [0, 0, 0], normal: [0, 1]}\n", "contacts[0].point"),
    ("contacts:\n- {point: [.nan, 0, 0], normal: [0, 0, 1]}\n", "contacts[0].point[0]"),
    ("contacts:\n- {point: [0, 0, 0], normal: [0, 0, 0]}\n", "contacts[0].normal"),
    ("normal_rows:\n- [0, 1, 0]\ngaps: [-1]\n", "gaps[0]"),
    ("margin: -1\ndirectives:\n- add_model: {name: cube, file: "
     "package://primitives/contact_modes/cube.sdf}\n", "margin"),
    ("locked_joints: [nope]\ndirectives:\n- add_model: {name: cube, file: "
     "package://primitives/contact_modes/cube.sdf}\n", "locked_joints[0]"),
    ("directives:\n- add_model: {name: x, file: nope.sdf}\n", "directives[0].add_model.file"),
]


@pytest.mark.parametrize("text, field", HOSTILE_SCENES, ids=[f for _, f in HOSTILE_SCENES])
def test_hostile_scene(tmp_path, capsys, text, field):
    path = tmp_path / "scene.yaml"
    path.write_text(text)
    _bad(capsys, _argv("scene", path, tmp_path / "runs"), tmp_path / "runs", field)


def test_bad_command_line_values(tmp_path, capsys):
    out = tmp_path / "runs"
    run = ["run", str(STRAIGHT), "--no-replay", "--quiet", "--output-dir", str(out)]
    _bad(capsys, [*run, "--duration", "nan"], out, "--duration", located=False)
    _bad(capsys, [*run, "--duration", "-1"], out, "--duration", located=False)
    (tmp_path / "a_file").write_text("x")
    _bad(capsys, [*run[:-1], str(tmp_path / "a_file" / "sub"), "--duration", "0.01"], out,
         "--output-dir", located=False)
    _bad(capsys, ["rearrange", "singulate", "--time-limit", "nan"], out, "--time-limit",
         located=False)
    _bad(capsys, ["modes", "box1_points", "--tangent-planes", "-2"], out, "--tangent-planes",
         located=False)


def test_hostile_name_stays_under_the_output_dir(tmp_path, capsys):
    """`name: ../../x` is sanitised by the run folder code: the folder stays under TMP."""
    path = tmp_path / "scenario.yaml"
    path.write_text(f"base: {STRAIGHT}\nname: ../../x\n")
    out = tmp_path / "deep" / "runs"
    assert main(_argv("scenario", path, out)) == 0
    made = [p for p in tmp_path.rglob("*") if p.is_dir() and p.parent == out]
    assert len(made) == 1 and made[0].resolve().is_relative_to(out.resolve())
    assert not (tmp_path / "x").exists() and not (tmp_path.parent / "x").exists()


def test_zero_tangent_planes_counts_equal_cs_modes(tmp_path, capsys):
    """`tangent_planes: 0` is valid: without tangent rows the modes are the cs-modes."""
    import json

    path = tmp_path / "scene.yaml"
    corners = [[x, y, -0.5] for x in (-0.5, 0.5) for y in (-0.5, 0.5)]
    path.write_text("tangent_planes: 0\ncontacts:\n" + "".join(
        f"- {{point: {p}, normal: [0, 0, 1]}}\n" for p in corners))
    for method in ("partial", "zonotope", "brute-force"):
        capsys.readouterr()
        assert main(["modes", str(path), "--json", "--method", method]) == 0
        out = json.loads(capsys.readouterr().out)
        assert out["tangent_planes"] == 0 and out["modes"] == out["cs_modes"] == 10, out
    assert main(["modes", "box1", "--json", "--tangent-planes", "0"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["modes"] == out["cs_modes"] == 10


def test_show_on_a_scene_without_contacts(tmp_path, capsys):
    path = tmp_path / "apart.yaml"
    path.write_text("directives:\n- add_model: {name: cube, file: "
                    "package://primitives/contact_modes/cube.sdf}\n")
    assert main(["modes", str(path), "--show", "--output-dir", str(tmp_path / "runs")]) == 0
    assert (next((tmp_path / "runs").iterdir()) / "replay.html").is_file()


# --- Shipped files load, and their dumps load back ----------------------------------------

@pytest.mark.parametrize("path", SCENARIOS + PRIMITIVE_RUNS,
                         ids=[p.stem for p in SCENARIOS + PRIMITIVE_RUNS])
def test_shipped_scenario_and_its_dump_load(tmp_path, path):
    from systems.run_command import load

    scenario = load(path)[0]
    dumped = tmp_path / path.name
    dumped.write_text(dump_scenario(scenario))  # what a run folder stores
    assert dump_scenario(load(dumped)[0]) == dump_scenario(scenario)


def test_shipped_problems_and_scenes_load():
    from systems.rearrangement.problem_files import load_problem

    for path in PROBLEMS:
        load_problem(path)
    for path in SCENES:
        scene_rows(load_scene(path), path)


# --- Property test: one mutated field of every shipped file ---------------------------------

def _is_union(schema: object) -> bool:
    import types

    return typing.get_origin(schema) in (typing.Union, types.UnionType)


def _tagged(schema: object, tag: str) -> object:
    """The member of a union that a `!Tag` picks."""
    for option in typing.get_args(schema) if _is_union(schema) else (schema,):
        if getattr(option, "__name__", "") == tag:
            return option
    return schema


def _leaves(node: yaml.Node, schema: object, path: list, out: list) -> None:
    """(path, node, type, check) of every scalar of `node`, following tags into unions."""
    if node.tag.startswith("!") and _is_union(schema):
        schema = _tagged(schema, node.tag[1:])
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            sub = _child(schema, key.value)
            if sub is not None:
                _leaves(value, sub, [*path, key.value], out)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _leaves(item, _item(schema), [*path, i], out)
    else:
        out.append((path, node))


def _child(schema: object, key: str) -> object:
    if _is_union(schema):
        schema = [o for o in typing.get_args(schema) if o is not type(None)][0]
    if typing.get_origin(schema) is dict:
        return typing.get_args(schema)[1]
    fields = schema_fields(schema)
    return None if fields is None else fields.get(key)


def _item(schema: object) -> object:
    if _is_union(schema):
        schema = [o for o in typing.get_args(schema) if o is not type(None)][0]
    args = typing.get_args(schema)
    return args[0] if args else float


def _check_of(root: type, node_root: yaml.Node, path: list) -> tuple[object, object]:
    """(type, Check) of the leaf at `path`, following the file's tags."""
    schema, node, check = root, node_root, None
    for part in path:
        if node.tag.startswith("!") and _is_union(schema):
            schema = _tagged(schema, node.tag[1:])
        if isinstance(part, int):
            is_vector = check is not None and (check.length or check.item is not None)
            check = check.item if is_vector else check
            schema, node = _item(schema), node.value[part]
            continue
        if _is_union(schema):
            schema = [o for o in typing.get_args(schema) if o is not type(None)][0]
        node = next(v for k, v in node.value if k.value == part)
        if typing.get_origin(schema) is dict:
            schema = typing.get_args(schema)[1]
            continue
        check = field_checks(schema).get(part)
        schema = schema_fields(schema)[part]
    if _is_union(schema):
        schema = [o for o in typing.get_args(schema) if o is not type(None)][0]
    return schema, check


# Fields whose value is a name that must exist (or a file): an unknown one is invalid.
NAME_FIELDS = re.compile(r"^(task\.body|task\.hole|task\.holes\[\d+\]|pose_source\.bodies\[\d+\]"
                         r"|arm_driver\.model_name|support_pads\[\d+\]\.body|problem"
                         r"|plan2d\.problem"
                         r"|goals\[\d+\]\.object_class|locked_joints\[\d+\]"
                         r"|directives\[\d+\]\.add_model\.file)$")
# Fields whose every value is valid whatever the mutation's kind (free text).
FREE_TEXT = re.compile(r"^(name|description|objects\[\d+\]\.color|base)$")


def _dotted(path: list) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out


def _mutations(kind: type, check, field: str, text: str) -> list[tuple[str, str]]:
    """(mutation kind, new YAML value) that are invalid for this field, per the table."""
    out = []
    if not FREE_TEXT.match(field):
        out.append(("wrong type", "{bogus: 1}"))
    if kind is float:
        out.append(("nan", ".nan"))
        if check is None or not check.infinite:
            out.append(("inf", ".inf"))
    if kind in (float, int) and check is not None:
        for name, value in (("negative", -1.0), ("zero", 0.0)):
            if not check.allows(value):
                out.append((name, "-1" if value else "0"))
    if kind is str and (NAME_FIELDS.match(field) or (check is not None and check.choices)):
        out.append(("unknown name", "no_such_name.yaml" if field == "problem"
                    or field.endswith(".file") else "no_such_name"))
    return out


def _cases() -> list[tuple[str, Path, type]]:
    files = [("scenario", p, RearrangementScenario if has_field(p, "problem")
              else PullingScenario) for p in SCENARIOS]
    files += [("problem", p, Problem) for p in PROBLEMS]
    files += [("scene", p, ModesScene) for p in SCENES]
    files += [("scenario", p, PrimitivesScenario) for p in PRIMITIVE_RUNS]
    files += [("amp-scene", p, PrimitivesScene) for p in AMP_SCENES]
    files += [("problem2d", p, Problem2DFile) for p in PROBLEMS_2D]
    files += [("scenario", p, Execute2DScenario) for p in RUNS_2D]
    return files


FILES = _cases()


def _file_mutations(kind: str, path: Path, schema: type) -> list:
    node = yaml.compose(path.read_text(), Loader=yaml.SafeLoader)
    leaves: list = []
    _leaves(node, schema, [], leaves)
    out = []
    for field_path, leaf in leaves:
        field = _dotted(field_path)
        leaf_type, check = _check_of(schema, node, field_path)
        for mutation in _mutations(leaf_type, check, field, leaf.value):
            out.append((field_path, field, mutation))
    return out


MUTATIONS = {path: _file_mutations(kind, path, schema) for kind, path, schema in FILES}


def test_every_shipped_file_has_mutations():
    assert all(MUTATIONS[p] for _, p, _ in FILES)
    kinds = {m[2][0] for ms in MUTATIONS.values() for m in ms}
    assert kinds == {"wrong type", "nan", "inf", "negative", "zero", "unknown name"}


def _mutated(path: Path, field_path: list, value: str, folder: Path) -> Path:
    node = yaml.compose(path.read_text(), Loader=yaml.SafeLoader)
    parent, key = node, field_path[-1]
    for part in field_path[:-1]:
        parent = parent.value[part] if isinstance(part, int) else next(
            v for k, v in parent.value if k.value == part)
    new = yaml.compose(f"x: {value}", Loader=yaml.SafeLoader).value[0][1]
    if isinstance(key, int):
        parent.value[key] = new
    else:
        parent.value = [(k, new if k.value == key else v) for k, v in parent.value]
    for k, v in node.value:  # a base file is found next to the original
        if k.value == "base" and isinstance(v, yaml.ScalarNode):
            v.value = str((path.parent / v.value).resolve())
    out = folder / path.name
    out.write_text(yaml.serialize(node))
    return out


@settings(max_examples=200, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_mutated_shipped_file_exits_2_with_one_line(capsys, data):
    group = data.draw(st.sampled_from(["scenario", "problem", "scene", "amp-scene",
                                       "problem2d"]),
                      label="kind")
    kind, path, _ = data.draw(st.sampled_from([f for f in FILES if f[0] == group]),
                              label="file")
    field_path, field, (mutation, value) = data.draw(st.sampled_from(MUTATIONS[path]),
                                                     label="mutation")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        bad = _mutated(path, field_path, value, folder)
        out = folder / "runs"
        line = _bad(capsys, _argv(kind, bad, out), out, field)
        assert str(bad) in line, line
        SEEN.add((kind, mutation))


SEEN: set = set()


def test_property_examples_covered_every_kind():
    """Runs after the property test (file order): every file kind met every mutation kind
    its files have."""
    if not SEEN:
        pytest.skip("the property test did not run")
    assert {k for k, _ in SEEN} == {"scenario", "problem", "scene", "amp-scene", "problem2d"}
    assert {m for _, m in SEEN} == {"wrong type", "nan", "inf", "negative", "zero",
                                    "unknown name"}


def test_dataclass_checks_name_real_fields():
    """Every `__checks__` entry names a field of its class (a typo would check nothing)."""
    import hardware.arm_driver
    import hardware.finger_driver
    import hardware.pose_source
    import hardware.pusher_driver
    import planning.rearrangement.problem as problem
    import systems.contact_modes.scene_files as scenes
    import systems.primitives.problem2d_files as problems_2d
    import systems.primitives.scenario as primitives
    import systems.primitives.scene_files as amp_scenes
    import systems.pulling.scenario as pulling
    import systems.rearrangement.scenario as rearrangement

    modules = [hardware.arm_driver, hardware.finger_driver, hardware.pose_source,
               hardware.pusher_driver, problem, scenes, pulling, rearrangement, primitives,
               amp_scenes, problems_2d]
    seen = 0
    for module in modules:
        for cls in vars(module).values():
            if dc.is_dataclass(cls) and isinstance(cls, type) and "__checks__" in vars(cls):
                names = {f.name for f in dc.fields(cls)}
                assert set(cls.__checks__) <= names, (cls, set(cls.__checks__) - names)
                seen += 1
    assert seen >= 10

"""Overrides keep their type (issue point 4): in a `base:` chain, an untagged mapping that
overrides a tagged union field merges into the base's type; a tag changes the type. Every
union field of both scenario kinds is found by introspection, so a new one is covered."""

import dataclasses as dc
import types
import typing

import pytest
import yaml
from pydrake.common.yaml import yaml_dump_typed

from systems.pulling.controller import StraightPull
from systems.pulling.planned_pull import PlannedPull
from systems.pulling.scenario import PullingScenario
from systems.rearrangement.scenario import RearrangementScenario
from systems.scenario_files import load_chain
from systems.yaml_schema import field_checks, schema_fields


def union_fields(cls: type, prefix: str = "") -> list[tuple[str, tuple[type, ...]]]:
    """(field path, member types) of every field of dataclass `cls` that takes a `!Type` tag:
    a union of structs (`task`), or one of our config dataclasses (a device union with one
    member so far: `arm_driver`, `pose_source`, `pusher_driver`, ...), nested ones included."""
    out = []
    for name, kind in typing.get_type_hints(cls).items():
        if name not in {f.name for f in dc.fields(cls)}:
            continue
        path = f"{prefix}{name}"
        if typing.get_origin(kind) in (typing.Union, types.UnionType):
            members = tuple(o for o in typing.get_args(kind) if o is not type(None))
            if all(schema_fields(m) is not None for m in members):
                out.append((path, members))
        elif dc.is_dataclass(kind):
            out.append((path, (kind,)))
            out.extend(union_fields(kind, f"{path}."))
    return out


def _valid(member: type) -> object:
    """`member()` with each list whose check wants a length it lacks (a PlannedPull's goal)
    filled in, so that its dump is a valid scenario value."""
    value = member()
    for name, check in field_checks(member).items():
        current = getattr(value, name, None)
        if isinstance(current, list) and check.length and len(current) not in check.length:
            setattr(value, name, [0.5] * check.length[0])
    return value


def _get(obj: object, path: str) -> object:
    for part in path.split("."):
        obj = getattr(obj, part)
    return obj


def _override_field(member: type) -> tuple[str, object, str]:
    """A field of `member` to override: (name, new value, its YAML), a float or a str."""
    defaults = member()
    for f in dc.fields(member):
        value = getattr(defaults, f.name)
        if isinstance(value, float) and not isinstance(value, bool) and value != float("inf"):
            new = value * 2 if value else 1.0
            return f.name, new, repr(new)
    for f in dc.fields(member):
        if isinstance(getattr(defaults, f.name), str):
            return f.name, "renamed", "renamed"
    raise AssertionError(f"{member.__name__} has no float or str field to override")


def _nested_yaml(path: str, body: str) -> str:
    """YAML setting field `path` (a.b.c) to the flow mapping `body`."""
    parts = path.split(".")
    text = f"{parts[-1]}: {body}"
    for part in reversed(parts[:-1]):
        text = f"{part}: {{{text}}}"
    return text + "\n"


KINDS = {PullingScenario: "pulling", RearrangementScenario: "rearrangement"}
CASES = [(cls, path, members) for cls in KINDS for path, members in union_fields(cls)]


def test_every_scenario_kind_has_union_fields():
    names = {(cls, path) for cls, path, _ in CASES}
    assert (PullingScenario, "task") in names and (PullingScenario, "arm_driver") in names
    assert (PullingScenario, "pose_source") in names
    assert (RearrangementScenario, "pusher_driver") in names
    assert (RearrangementScenario, "pose_source") in names


@pytest.mark.parametrize("cls, path, members", CASES,
                         ids=[f"{KINDS[c]}-{p}" for c, p, _ in CASES])
def test_untagged_override_keeps_the_base_type(tmp_path, cls, path, members):
    """For each member type of the union: a base with `field: !Member {...}` and an
    override `field: {x: new}` loads as Member with the base's other values and the new x."""
    for member in members:
        base_value = _valid(member)
        name, new, text = _override_field(member)
        dumped = yaml_dump_typed(base_value)  # every field of the member, written out
        body = yaml.safe_load(dumped) or {}
        flow = yaml.safe_dump(body, default_flow_style=True, width=10_000).strip()
        (tmp_path / "base.yaml").write_text(_nested_yaml(path, f"!{member.__name__} {flow}"))
        (tmp_path / "over.yaml").write_text(
            "base: base.yaml\n" + _nested_yaml(path, f"{{{name}: {text}}}"))
        scenario, _ = load_chain(tmp_path / "over.yaml", cls)
        value = _get(scenario, path)
        assert type(value) is member, (path, member)
        assert getattr(value, name) == new
        for f in dc.fields(member):
            if f.name != name:  # Drake's schema structs (Transform) compare by repr
                assert repr(getattr(value, f.name)) == repr(getattr(base_value, f.name)), f.name


@pytest.mark.parametrize("cls, path, members", CASES,
                         ids=[f"{KINDS[c]}-{p}" for c, p, _ in CASES])
def test_tagged_override_changes_the_type(tmp_path, cls, path, members):
    """With a tag the override picks its type (every ordered pair of members), and the
    base's values of the other type are not merged in."""
    for old in members:
        for new in members:
            (tmp_path / "base.yaml").write_text(_nested_yaml(path, f"!{old.__name__} {{}}"))
            (tmp_path / "over.yaml").write_text(
                "base: base.yaml\n" + _nested_yaml(path, f"!{new.__name__} {{}}"))
            scenario, _ = load_chain(tmp_path / "over.yaml", cls)
            assert type(_get(scenario, path)) is new


def test_planned_pull_goal_override_keeps_holes(tmp_path):
    """The issue's example: the base's PlannedPull and its holes, with the new goal."""
    (tmp_path / "base.yaml").write_text(
        "task: !PlannedPull {holes: [hole_2, hole_5], goal: [0.5, 0.1, 0], speed: 0.03}\n")
    (tmp_path / "over.yaml").write_text("base: base.yaml\ntask: {goal: [0.6, 0.2, 90]}\n")
    scenario, locator = load_chain(tmp_path / "over.yaml", PullingScenario)
    assert isinstance(scenario.task, PlannedPull)
    assert scenario.task.holes == ["hole_2", "hole_5"]
    assert scenario.task.goal == [0.6, 0.2, 90.0]
    assert scenario.task.speed == 0.03
    assert locator.where("task.goal").endswith("over.yaml:2")
    assert locator.where("task.holes").endswith("base.yaml:1")
    (tmp_path / "tag.yaml").write_text("base: base.yaml\ntask: !StraightPull {hole: hole_1}\n")
    scenario, _ = load_chain(tmp_path / "tag.yaml", PullingScenario)
    assert isinstance(scenario.task, StraightPull) and scenario.task.hole == "hole_1"
    assert scenario.task.speed == StraightPull().speed  # nothing of the PlannedPull


def test_override_two_levels_deep_keeps_the_type(tmp_path):
    """A chain of three files: the type set in the first survives two untagged overrides."""
    (tmp_path / "a.yaml").write_text("task: !PlannedPull {holes: [hole_1]}\n")
    (tmp_path / "b.yaml").write_text("base: a.yaml\ntask: {speed: 0.05}\n")
    (tmp_path / "c.yaml").write_text("base: b.yaml\ntask: {goal: [0.6, 0.2, 90]}\n")
    scenario, _ = load_chain(tmp_path / "c.yaml", PullingScenario)
    assert isinstance(scenario.task, PlannedPull)
    assert (scenario.task.holes, scenario.task.speed) == (["hole_1"], 0.05)

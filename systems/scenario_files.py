"""Scenario files, shared by every capability: YAML that a user edits, loaded into typed
dataclasses with `base:` chains, checked by `systems.yaml_schema`, and dumped back.

A scenario may name a `base` file whose fields it overrides: nested structs merge field by
field, lists are replaced, and an untagged mapping that overrides a tagged union field
(`task`, `arm_driver`, `pose_source`, ...) merges into the base's type (changing the type
needs the tag). Every mistake becomes a `ScenarioError` whose message is one line naming the
file, the line, the field and what was expected; `FieldLocator` finds the file and line of
a field for mistakes found after loading (a hole that does not exist, a body off the table).
"""

from __future__ import annotations

import dataclasses as dc
import types
import typing
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_dump_typed

from systems.errors import ScenarioError
from systems.models import PACKAGE_NAME, models_dir
from systems.yaml_schema import check_document, load_checked, read_yaml, schema_fields


@dc.dataclass
class FieldLocator:
    """Where each field of a loaded scenario was written: field path -> (file, line). The
    last file of a `base:` chain that sets a field wins."""

    path: Path
    lines: dict[str, tuple[Path, int]] = dc.field(default_factory=dict)

    def where(self, field: str) -> str:
        """`file:line` of `field` (or of its nearest written parent), else the file."""
        key = field
        while key:
            if key in self.lines:
                file, line = self.lines[key]
                return f"{file}:{line}"
            key = _parent(key)
        return str(self.path)

    def error(self, field: str, message: str) -> ScenarioError:
        """The one-line error `file:line: field: message`."""
        return ScenarioError(f"{self.where(field)}: {field}: {message}")

    def error_from(self, message: str) -> ScenarioError:
        """The one-line error of a check's message `field: what is wrong` (a ValueError's),
        at the field's line; a message naming no field gets the file only."""
        field, sep, rest = message.partition(": ")
        if not sep or not field or " " in field:
            return ScenarioError(f"{self.path}: {message}")
        return self.error(field, rest)

    @classmethod
    def of(cls, path: Path, node: yaml.Node | None) -> FieldLocator:
        """The locator of one file's node tree (no base chain: problem and scene files)."""
        return cls(path, field_lines(node, path))


def _parent(field: str) -> str:
    cut = max(field.rfind("."), field.rfind("["))
    return field[:cut] if cut > 0 else ""


def field_lines(node: yaml.Node | None, file: Path, prefix: str = "") -> dict:
    """Field path -> (file, 1-based line) of every mapping key and list item in `node`."""
    out: dict[str, tuple[Path, int]] = {}
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            name = f"{prefix}.{key.value}" if prefix else str(key.value)
            out[name] = (file, key.start_mark.line + 1)
            out.update(field_lines(value, file, name))
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            name = f"{prefix}[{i}]"
            out[name] = (file, item.start_mark.line + 1)
            out.update(field_lines(item, file, name))
    return out


def load_chain(path: Path, cls: type, seen: tuple[Path, ...] = ()) -> tuple[object, FieldLocator]:
    """Loads scenario dataclass `cls` from `path` over the values of its `base` file (and
    that file's base, ...); `base` keeps the name given in `path`. Returns the scenario and
    where each of its fields was written."""
    path = path.resolve()
    if path in seen:
        raise ScenarioError(f"{path}: base: the chain of base files loops back to this file")
    node = read_yaml(path, ScenarioError, "scenario file", allow_empty=True)
    if node is not None and not isinstance(node, yaml.MappingNode):
        raise ScenarioError(f"{path}: (top level): expected a mapping of {cls.__name__} fields")
    base = _base_of(node)
    defaults, locator = cls(), FieldLocator(path)
    if base:
        base_path = (path.parent / base).resolve()
        if not base_path.is_file():
            raise ScenarioError(f"{path}:{_line_of(node, 'base')}: base: no such scenario "
                                f"file '{base}'")
        defaults, locator = load_chain(base_path, cls, (*seen, path))
    if node is not None:
        keep_union_types(node, cls, defaults)
        check_document(path, node, cls, ScenarioError)
    scenario = load_checked(path, node, cls, ScenarioError, defaults)
    scenario.base = base
    locator.path = path
    new = field_lines(node, path)
    for field in new:  # a list in this file replaces the base's list
        if field + "[0]" in new or _is_list(node, field):
            for old in [k for k in locator.lines if k.startswith(field + "[")]:
                del locator.lines[old]
    locator.lines.update(new)
    return scenario, locator


def keep_union_types(node: yaml.Node, schema: type, defaults: object) -> None:
    """Tags each untagged mapping that overrides a union-typed field with the type of the
    base's value, so that `task: {goal: ...}` over a `!PlannedPull` stays a PlannedPull."""
    fields = schema_fields(schema)
    if fields is None or not isinstance(node, yaml.MappingNode) or defaults is None:
        return
    for key, value in node.value:
        kind = fields.get(key.value)
        if kind is None or not isinstance(value, yaml.MappingNode):
            continue
        current = getattr(defaults, key.value, None)
        if typing.get_origin(kind) in (typing.Union, types.UnionType):
            options = [o for o in typing.get_args(kind) if o is not type(None)]
            if value.tag.startswith("!") or current is None:
                continue
            if len(options) > 1 and type(current) in options:
                value.tag = "!" + type(current).__name__
            keep_union_types(value, type(current), current)
        elif schema_fields(kind) is not None:
            keep_union_types(value, kind, current)


def _is_list(node: yaml.Node | None, field: str) -> bool:
    """Whether top-level `field` of `node` is a (possibly empty) list."""
    for key, value in getattr(node, "value", []):
        if key.value == field:
            return isinstance(value, yaml.SequenceNode)
    return False


def _base_of(node: yaml.Node | None) -> str:
    if not isinstance(node, yaml.MappingNode):
        return ""
    for key, value in node.value:
        if key.value == "base":
            if not isinstance(value, yaml.ScalarNode):
                raise ScenarioError(f"line {key.start_mark.line + 1}: base: expected a file "
                                    "name")
            return value.value
    return ""


def _line_of(node: yaml.Node | None, field: str) -> int:
    for key, _ in getattr(node, "value", []):
        if key.value == field:
            return key.start_mark.line + 1
    return 1


def dump_scenario(scenario: object) -> str:
    """The fully resolved scenario as YAML, what a run folder stores: every field is merged
    in already, so it names no base file."""
    return yaml_dump_typed(dc.replace(scenario, base=""))


class _TagBlindLoader(yaml.SafeLoader):
    """A safe loader that reads `!Tag` nodes (Drake's variant tags) as plain values."""


_TagBlindLoader.add_multi_constructor(
    "!", lambda loader, suffix, node: loader.construct_mapping(node)
    if isinstance(node, yaml.MappingNode) else None)


def has_field(path: Path, field: str, seen: tuple[Path, ...] = ()) -> bool:
    """Whether the scenario file `path` or its chain of base files sets top-level `field`
    (how `primitives run` tells the kinds of scenario apart)."""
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


def find_file(name: str, folder: Path, what: str) -> Path:
    """A path as given, else `folder/<name>` or `folder/<name>.yaml`."""
    for candidate in (Path(name), folder / name, folder / f"{name}.yaml"):
        if candidate.is_file():
            return candidate
    raise ScenarioError(f"{name}: no such {what} (nor in {folder})")


def resolve_model_file(url: str, relative_to: Path) -> str:
    """A model file URL checked to exist: `package://primitives/...` stays, a relative path
    becomes a `file://` URL (relative to the folder of file `relative_to`). Raises
    ValueError saying what is wrong."""
    if url.startswith("package://"):
        package, _, rest = url[len("package://"):].partition("/")
        if package != PACKAGE_NAME:  # drake_models would need the network.
            raise ValueError(f"unknown package '{package}' in '{url}'; expected "
                             f"package://{PACKAGE_NAME}/...")
        resolved = models_dir() / rest
    elif url.startswith("file://"):
        resolved = Path(url[len("file://"):])
    else:
        resolved = (relative_to.parent / url).resolve()
        url = f"file://{resolved}"
    if not resolved.is_file():
        raise ValueError(f"no such model file '{url}'")
    return url


def resolve_directive_files(directives: list, locator: FieldLocator) -> None:
    """Checks that the model file of every directive exists; makes relative paths absolute
    (relative to the file that wrote them)."""
    for i, directive in enumerate(directives):
        for kind in ("add_model", "add_directives"):
            item = getattr(directive, kind)
            if item is None:
                continue
            field = f"directives[{i}].{kind}.file"
            written_in = locator.lines.get(field, (locator.path, 0))[0]
            try:
                item.file = resolve_model_file(item.file, written_in)
            except ValueError as e:
                raise locator.error(field, str(e)) from None

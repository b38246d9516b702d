"""Checks a YAML document against a typed schema before Drake's `yaml_load_typed` reads it,
so that a mistake is reported as one line with the file, the line, the field's path and
what was expected (Drake's own messages name neither the file nor the field's path).

Schemas are Python dataclasses or Drake's bound structs (which list `__fields__`). Types
this checker does not know (numpy arrays, Drake's stochastic variants) are left to
`yaml_load_typed`, whose error is then reported with the file name.
"""

from __future__ import annotations

import dataclasses as dc
import types
import typing
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed


class SchemaError(ValueError):
    """A YAML document does not match its schema."""

    def __init__(self, line: int, field: str, message: str):
        super().__init__(f"line {line}: {field}: {message}")
        self.line, self.field, self.message = line, field, message


def schema_fields(schema: type) -> dict[str, object] | None:
    """Field name -> type of a dataclass or Drake struct; None for other types."""
    if dc.is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return {f.name: hints[f.name] for f in dc.fields(schema)}
    fields = getattr(schema, "__fields__", None)
    if isinstance(fields, tuple) and all(hasattr(f, "name") for f in fields):
        return {f.name: f.type for f in fields}
    return None


def compose(text: str) -> yaml.Node | None:
    """The YAML node tree of `text` (tags are kept, nothing is constructed)."""
    return yaml.compose(text, Loader=yaml.SafeLoader)


def check_node(node: yaml.Node, schema: object, path: str) -> None:
    """Raises SchemaError where `node` does not match `schema` (checks recursively).
    Normalizes `node` in place for `yaml_load_typed` (see the struct case)."""
    origin = typing.get_origin(schema)
    if origin in (typing.Union, types.UnionType):
        _check_union(node, typing.get_args(schema), path)
    elif origin in (list, tuple):
        _check_list(node, typing.get_args(schema), path)
    elif origin is dict:
        _check_dict(node, typing.get_args(schema), path)
    elif schema in (float, int, bool, str):
        _check_scalar(node, schema, path)
    elif (fields := schema_fields(schema)) is not None:
        _check_tag(node, (schema,), path)
        if node.tag.startswith("!"):
            # A `!Type` tag on a field of one type only (a device union with a single
            # member so far): Drake's loader accepts tags on unions only, so drop it.
            node.tag = yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG
        _check_struct(node, schema, fields, path)


def _fail(node: yaml.Node, path: str, message: str) -> typing.NoReturn:
    raise SchemaError(node.start_mark.line + 1, path or "(top level)", message)


def _kind(node: yaml.Node) -> str:
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    return repr(node.value)


def _check_struct(node: yaml.Node, schema: type, fields: dict, path: str) -> None:
    if not isinstance(node, yaml.MappingNode):
        _fail(node, path, f"expected a mapping of {schema.__name__} fields, got {_kind(node)}")
    for key_node, value_node in node.value:
        key = key_node.value
        if key not in fields:
            known = ", ".join(fields)
            _fail(key_node, _join(path, key), f"unknown field; expected one of: {known}")
        check_node(value_node, fields[key], _join(path, key))


def _check_scalar(node: yaml.Node, kind: type, path: str) -> None:
    if not isinstance(node, yaml.ScalarNode):
        _fail(node, path, f"expected a {kind.__name__}, got {_kind(node)}")
    if kind is str:
        return
    if not _parses_as(node.value, kind):
        _fail(node, path, f"expected a {kind.__name__}, got {_kind(node)}")


def _parses_as(text: str, kind: type) -> bool:
    """Whether Drake's loader reads scalar `text` as a `kind` (it accepts 3.0e4, which
    YAML 1.1 would call a string)."""
    if kind is bool:
        return text.lower() in ("true", "false", "yes", "no", "on", "off")
    if kind is float and text.lower() in (".inf", "+.inf", "-.inf", ".nan"):
        return True  # YAML's infinities and NaN (yaml_dump_typed writes .inf)
    try:
        kind(text)
    except ValueError:
        return False
    return True


def _check_list(node: yaml.Node, args: tuple, path: str) -> None:
    if not isinstance(node, yaml.SequenceNode):
        _fail(node, path, f"expected a list, got {_kind(node)}")
    item = args[0] if args else object
    for i, child in enumerate(node.value):
        check_node(child, item, f"{path}[{i}]")


def _check_dict(node: yaml.Node, args: tuple, path: str) -> None:
    if not isinstance(node, yaml.MappingNode):
        _fail(node, path, f"expected a mapping, got {_kind(node)}")
    value_type = args[1] if len(args) == 2 else object
    for key_node, value_node in node.value:
        check_node(value_node, value_type, _join(path, key_node.value))


def _check_union(node: yaml.Node, options: tuple, path: str) -> None:
    named = [o for o in options if o is not type(None)]
    if type(None) in options and isinstance(node, yaml.ScalarNode) and node.value in ("", "null"):
        return
    tag = node.tag[1:] if node.tag.startswith("!") else None
    if tag is None:  # Drake's loader reads an untagged value as the first type
        check_node(node, named[0], path)
        return
    for option in named:
        if getattr(option, "__name__", "") == tag:
            fields = schema_fields(option)
            if fields is None:
                check_node(node, option, path)
            else:
                _check_struct(node, option, fields, path)  # the tag stays: it picks the type
            return
    _check_tag(node, named, path)


def _check_tag(node: yaml.Node, options: typing.Sequence[type], path: str) -> None:
    """Fails if `node` has a `!Type` tag that names none of `options`."""
    if not node.tag.startswith("!"):
        return
    names = [getattr(o, "__name__", "") for o in options]
    if node.tag[1:] not in names and all(_is_plain_name(n) for n in names):
        allowed = ", ".join("!" + n for n in names)
        _fail(node, path, f"unknown type tag {node.tag}; expected one of: {allowed}")


def _is_plain_name(name: str) -> bool:
    return name.isidentifier() and not name.startswith("_") and name.isascii()


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else str(key)


def read_checked(
    path: Path, schema: type, error: type[ValueError], what: str, allow_empty: bool = False
) -> yaml.Node | None:
    """Reads the YAML file `path` and checks it against `schema` (normalizing it for
    `load_checked`); every problem raises `error` with one line naming the file, the line
    and the field. `what` names the kind of file in messages ("scenario file"). An empty
    file gives None if `allow_empty`, else an error."""
    try:
        text = path.read_text()
    except OSError as e:
        raise error(f"{path}: cannot read the {what} ({e.strerror})") from None
    try:
        node = compose(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f":{mark.line + 1}" if mark else ""
        raise error(f"{path}{where}: not valid YAML ({getattr(e, 'problem', e)})") from None
    if node is None and allow_empty:
        return None
    if not isinstance(node, yaml.MappingNode):
        raise error(f"{path}: (top level): expected a mapping of {schema.__name__} fields")
    try:
        check_node(node, schema, "")
    except SchemaError as e:
        raise error(f"{path}:{e.line}: {e.field}: {e.message}") from None
    return node


def load_checked(
    path: Path, node: yaml.Node | None, schema: type, error: type[ValueError],
    defaults: object | None = None,
) -> object:
    """Drake's `yaml_load_typed` of a node from `read_checked`, over `defaults`; its errors
    become `error` with the file's name."""
    if node is None:
        return defaults if defaults is not None else schema()
    try:
        return yaml_load_typed(schema=schema, data=yaml.serialize(node), defaults=defaults)
    except Exception as e:  # noqa: BLE001 - Drake raises RuntimeError/ValueError/TypeError.
        raise error(f"{path}: {' '.join(str(e).split())}") from None

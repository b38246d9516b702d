"""Checks a YAML document against a typed schema before Drake's `yaml_load_typed` reads it,
so that a mistake is reported as one line with the file, the line, the field's path and
what was expected (Drake's own messages name neither the file nor the field's path).

Schemas are Python dataclasses or Drake's bound structs (which list `__fields__`). Types
this checker does not know (Drake's stochastic variants) are left to `yaml_load_typed`,
whose error is then reported with the file name; numpy arrays are read as lists of floats.

Values are checked too, where the YAML line is known: every float must be finite unless its
field allows infinity, and a field may carry a `Check` (positive, a probability, a list of 3
numbers, one of some names, ...). A dataclass lists its fields' checks in a class attribute
`__checks__ = {"rate_hz": POSITIVE, ...}` (merged over its base classes); Drake's config
structs have theirs in `DRAKE_CHECKS`. Checks of several fields together, and of names that
need the models, come after loading (`systems.scenario_files.FieldLocator`).
"""

from __future__ import annotations

import dataclasses as dc
import math
import types
import typing
from pathlib import Path

import numpy as np
import yaml
from pydrake.common import schema as drake_schema
from pydrake.common.yaml import yaml_load_typed
from pydrake.geometry import Rgba
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import GetIntegrationSchemes, SimulatorConfig
from pydrake.visualization import VisualizationConfig

from planning.value_checks import (  # noqa: F401 - re-exported for the schemas
    COUNT,
    FINITE,
    FRACTION,
    NON_NEGATIVE,
    NON_NEGATIVE_INT,
    POSITIVE,
    POSITIVE_OR_INF,
    PROBABILITY,
    SEED,
    Check,
    one_of,
    vector,
)

DRAKE_CHECKS: dict[type, dict[str, Check]] = {
    MultibodyPlantConfig: {
        "time_step": Check("a time step >= 0 (0: continuous)", lambda v: v >= 0),
        "penetration_allowance": POSITIVE,
        "stiction_tolerance": POSITIVE,
        "sap_near_rigid_threshold": NON_NEGATIVE,
        "contact_model": one_of("point", "hydroelastic", "hydroelastic_with_fallback"),
        "discrete_contact_approximation": one_of("", "tamsi", "sap", "similar", "lagged"),
        "contact_surface_representation": one_of("triangle", "polygon"),
    },
    SimulatorConfig: {
        "integration_scheme": one_of(*GetIntegrationSchemes()),
        "max_step_size": POSITIVE,
        "accuracy": POSITIVE,
        "start_time": NON_NEGATIVE,
        "target_realtime_rate": NON_NEGATIVE,
    },
    VisualizationConfig: {
        "publish_period": POSITIVE,
        "initial_proximity_alpha": FRACTION,
    },
    Rgba: {"rgba": vector(3, 4, item=FRACTION)},
    drake_schema.Transform: {"translation": vector(3)},
    drake_schema.Rotation.Rpy: {"deg": vector(3)},
    drake_schema.Rotation.AngleAxis: {"axis": vector(3)},
}
"""Checks of the fields of Drake's config structs (see `Check`)."""


def field_checks(schema: type) -> dict[str, Check]:
    """Field name -> Check of a dataclass (its and its bases' `__checks__`) or Drake struct."""
    out: dict[str, Check] = dict(DRAKE_CHECKS.get(schema, {}))
    for cls in reversed(getattr(schema, "__mro__", ())):
        out.update(vars(cls).get("__checks__", {}))
    return out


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


def check_node(node: yaml.Node, schema: object, path: str, check: Check | None = None) -> None:
    """Raises SchemaError where `node` does not match `schema` or `check` (checks
    recursively). Normalizes `node` in place for `yaml_load_typed` (see the struct case)."""
    origin = typing.get_origin(schema)
    if origin in (typing.Union, types.UnionType):
        _check_union(node, typing.get_args(schema), path, check)
    elif origin in (list, tuple):
        _check_list(node, typing.get_args(schema), path, check)
    elif origin is dict:
        _check_dict(node, typing.get_args(schema), path, check)
    elif schema is np.ndarray:  # Drake's Eigen vectors: a list of floats
        _check_list(node, (float,), path, check)
    elif schema in (float, int, bool, str):
        _check_scalar(node, schema, path, check)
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
    checks = field_checks(schema)
    for key_node, value_node in node.value:
        key = key_node.value
        if key not in fields:
            known = ", ".join(fields)
            _fail(key_node, _join(path, key), f"unknown field; expected one of: {known}")
        check_node(value_node, fields[key], _join(path, key), checks.get(key))


def _check_scalar(node: yaml.Node, kind: type, path: str, check: Check | None = None) -> None:
    if not isinstance(node, yaml.ScalarNode):
        _fail(node, path, f"expected a {kind.__name__}, got {_kind(node)}")
    if kind is str:
        if check is not None and check.choices and node.value not in check.choices:
            _fail(node, path, f"expected {check.expected}, got {_kind(node)}")
        return
    if not _parses_as(node.value, kind):
        _fail(node, path, f"expected {_article(kind.__name__)}, got {_kind(node)}")
    if kind is bool:
        return
    if kind is float and check is None:
        check = FINITE
    if check is not None and not check.allows(scalar_value(node.value)):
        _fail(node, path, f"expected {check.expected}, got {node.value}")


def _article(name: str) -> str:
    return f"an {name}" if name[0] in "aeiou" else f"a {name}"


def scalar_value(text: str) -> float:
    """The number that Drake's loader reads from the YAML scalar `text` (`.inf`, `.nan`, ...
    included)."""
    special = {".inf": math.inf, "+.inf": math.inf, "-.inf": -math.inf, ".nan": math.nan}
    return special[text.lower()] if text.lower() in special else float(text)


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


def _check_list(node: yaml.Node, args: tuple, path: str, check: Check | None = None) -> None:
    if not isinstance(node, yaml.SequenceNode):
        _fail(node, path, f"expected a list, got {_kind(node)}")
    if check is not None and check.length and len(node.value) not in check.length:
        got = "[" + ", ".join(_text(child) for child in node.value) + "]"
        _fail(node, path, f"expected {check.expected}, got {got}")
    item = args[0] if args else object
    is_vector = check is not None and (bool(check.length) or check.item is not None)
    item_check = check.item if is_vector else check  # a number's check holds for each item
    for i, child in enumerate(node.value):
        check_node(child, item, f"{path}[{i}]", item_check)


def _text(node: yaml.Node) -> str:
    return node.value if isinstance(node, yaml.ScalarNode) else _kind(node)


def _check_dict(node: yaml.Node, args: tuple, path: str, check: Check | None = None) -> None:
    if not isinstance(node, yaml.MappingNode):
        _fail(node, path, f"expected a mapping, got {_kind(node)}")
    value_type = args[1] if len(args) == 2 else object
    for key_node, value_node in node.value:
        check_node(value_node, value_type, _join(path, key_node.value), check)


def _check_union(node: yaml.Node, options: tuple, path: str, check: Check | None = None
                 ) -> None:
    named = [o for o in options if o is not type(None)]
    if type(None) in options and isinstance(node, yaml.ScalarNode) and node.value in ("", "null"):
        return
    tag = node.tag[1:] if node.tag.startswith("!") else None
    if tag is None:  # Drake's loader reads an untagged value as the first type
        check_node(node, named[0], path, check)
        return
    for option in named:
        if getattr(option, "__name__", "") == tag:
            fields = schema_fields(option)
            if fields is None:
                check_node(node, option, path, check)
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


def read_yaml(path: Path, error: type[ValueError], what: str,
              allow_empty: bool = False) -> yaml.Node | None:
    """The node tree of the YAML file `path` (nothing constructed). An unreadable file or
    bad YAML raises `error` with one line; `what` names the kind of file ("scenario file").
    An empty file gives None if `allow_empty`, else an error."""
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as e:
        reason = getattr(e, "strerror", None) or "not UTF-8 text"
        raise error(f"{path}: cannot read the {what} ({reason})") from None
    try:
        node = compose(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f":{mark.line + 1}" if mark else ""
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise error(f"{path}{where}: not valid YAML ({problem})") from None
    if node is None and not allow_empty:
        raise error(f"{path}: the {what} is empty")
    return node


def check_document(path: Path, node: yaml.Node, schema: type, error: type[ValueError]) -> None:
    """Checks a top-level node against `schema` (normalizing it for `load_checked`); every
    problem raises `error` as `file:line: field: message`."""
    if not isinstance(node, yaml.MappingNode):
        raise error(f"{path}:1: (top level): expected a mapping of {schema.__name__} fields")
    try:
        check_node(node, schema, "")
    except SchemaError as e:
        raise error(f"{path}:{e.line}: {e.field}: {e.message}") from None


def read_checked(
    path: Path, schema: type, error: type[ValueError], what: str, allow_empty: bool = False
) -> yaml.Node | None:
    """`read_yaml` and `check_document` in one step."""
    node = read_yaml(path, error, what, allow_empty)
    if node is not None:
        check_document(path, node, schema, error)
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

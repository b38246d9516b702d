"""Where the project's models live, and how a Drake Parser finds them offline."""

from __future__ import annotations

from pathlib import Path

from pydrake.multibody.parsing import Parser

from systems.paths import MODELS_DIR

PACKAGE_NAME = "primitives"


def models_dir() -> Path:
    """The repository's `models/` folder, registered as `package://primitives/`."""
    return MODELS_DIR


def configure_parser(parser: Parser) -> Parser:
    """Registers `package://primitives/` with `parser` (in the spirit of Drake's
    `ConfigureParser` for `drake_models`), so scenarios and tests load the shipped
    models without network access. Returns the parser for chaining."""
    package_map = parser.package_map()
    if not package_map.Contains(PACKAGE_NAME):
        package_map.Add(PACKAGE_NAME, str(models_dir()))
    return parser

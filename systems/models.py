"""Where the project's models live, and how a Drake Parser finds them offline."""

from __future__ import annotations

from pathlib import Path

from pydrake.multibody.parsing import ModelDirectives, Parser, ProcessModelDirectives
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.systems.framework import Diagram, DiagramBuilder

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


def model_diagram(directives: list, meshcat=None) -> tuple[Diagram, MultibodyPlant]:
    """The finalized continuous plant (and scene graph) of model `directives` (files already
    resolved) in a Diagram; with `meshcat`, drawn too. Drake's parse errors raise ValueError
    with its message on one line."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
    parser = configure_parser(Parser(plant))
    try:
        ProcessModelDirectives(ModelDirectives(directives=directives), plant, parser)
        plant.Finalize()
    except Exception as e:  # noqa: BLE001 - Drake's parser raises RuntimeError.
        raise ValueError(" ".join(str(e).split())) from None
    if meshcat is not None:
        from pydrake.visualization import AddDefaultVisualization

        AddDefaultVisualization(builder, meshcat)
    return builder.Build(), plant

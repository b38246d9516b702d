"""Pieces every station shares: the pose source with its `<body>.pose_measured` outputs,
the true body poses, the geometry query port and the Meshcat visualizer."""

from __future__ import annotations

from pydrake.geometry import Meshcat, SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.visualization import ApplyVisualizationConfig, VisualizationConfig

from hardware.pose_source import PoseSourceConfig, apply_pose_source_config


def add_observers(builder: DiagramBuilder, plant: MultibodyPlant, scene_graph: SceneGraph,
                  pose_source: PoseSourceConfig, visualization: VisualizationConfig,
                  meshcat: Meshcat | None, bodies: list[str] | None = None,
                  random_seed: int = 0) -> LeafSystem:
    """Asks the configured pose source to add itself for `bodies` (default: its own list)
    and exports its `<body>.pose_measured` ports; exports `body_poses` and `query_object`;
    draws the scene in `meshcat` if given. Returns the pose source."""
    bodies = list(pose_source.bodies if bodies is None else bodies)
    source = apply_pose_source_config(pose_source, builder, plant, bodies, random_seed)
    for name in bodies:
        port = f"{name}.pose_measured"
        builder.ExportOutput(source.GetOutputPort(port), port)
    builder.ExportOutput(plant.get_body_poses_output_port(), "body_poses")
    builder.ExportOutput(scene_graph.get_query_output_port(), "query_object")
    if meshcat is not None:
        ApplyVisualizationConfig(visualization, builder, meshcat=meshcat)
    return source

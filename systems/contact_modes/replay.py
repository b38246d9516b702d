"""Meshcat replay of a scene's contact modes (thesis Figure 4-10)."""

from pathlib import Path

import numpy as np

from systems.contact_modes.scene_files import SceneRows, build_model_scene
from systems.run_folder import make_run_folder
from systems.run_folder import write_replay as write_replay_html

ARROW_COLORS = {"contacting": (1.0, 0.85, 0.0, 1.0), "separating": (0.6, 0.2, 0.8, 1.0)}
"""Thesis Figure 4-10: yellow arrows for contacting contacts, purple for separating ones."""


def write_replay(built: SceneRows, lattice, output_dir: Path, name: str) -> Path:
    """Writes `replay.html`: one second per mode, each contact's velocity for the mode's sample
    velocity drawn as an arrow (yellow: contacting, purple: separating). Returns its path."""
    from pydrake.geometry import Meshcat, MeshcatParams

    meshcat = Meshcat(MeshcatParams(host="localhost"))
    if built.model is not None:
        diagram, _, context = build_model_scene(*built.model, meshcat=meshcat)
        diagram.ForcedPublish(context)
    length = 0.25 * max(float(np.ptp(built.points, axis=0).max(initial=0.0)), 1.0)
    center = built.points.mean(axis=0) if len(built.points) else np.zeros(3)
    meshcat.SetCameraPose(center + 4 * length * np.array([2.0, -3.0, 2.0]), center)
    _add_arrows(meshcat, built.points, length)
    meshcat.StartRecording(frames_per_second=1.0, set_visualizations_while_recording=False)
    for m in range(len(lattice)):
        _draw_mode(meshcat, built, lattice, m, length)
    folder = make_run_folder(Path(output_dir), f"modes-{name}")
    return write_replay_html(meshcat, folder)


def _add_arrows(meshcat, points: np.ndarray, length: float) -> None:
    from pydrake.geometry import Cylinder, Rgba, Sphere
    from pydrake.math import RigidTransform

    radius = 0.04 * length
    for i, p in enumerate(points):
        meshcat.SetObject(f"/modes/c{i}/point", Sphere(1.5 * radius), Rgba(0.1, 0.1, 0.1, 1))
        meshcat.SetTransform(f"/modes/c{i}/point", RigidTransform(p))
        for kind, rgba in ARROW_COLORS.items():
            meshcat.SetObject(f"/modes/c{i}/{kind}/shaft", Cylinder(radius, 1.0), Rgba(*rgba))
            meshcat.SetTransform(f"/modes/c{i}/{kind}/shaft", RigidTransform([0, 0, 0.5]))


def _draw_mode(meshcat, built: SceneRows, lattice, m: int, length: float) -> None:
    from pydrake.math import RigidTransform, RotationMatrix

    vel = built.velocity_maps @ lattice.samples[m]
    norms = np.linalg.norm(vel, axis=1)
    scale = length / norms.max() if norms.max() > 1e-12 else 0.0
    for i, p in enumerate(built.points):
        kind = "separating" if lattice.separating[m, i] else "contacting"
        other = "contacting" if kind == "separating" else "separating"
        shown = norms[i] * scale > 1e-3 * length
        rot = RotationMatrix.MakeFromOneVector(vel[i] if shown else [0, 0, 1.0], 2)
        path = f"/modes/c{i}/{kind}"
        meshcat.SetTransform(path, RigidTransform(rot, p), time_in_recording=float(m))
        meshcat.SetProperty(path, "scale", [1.0, 1.0, max(norms[i] * scale, 1e-6)],
                            time_in_recording=float(m))
        meshcat.SetProperty(path, "visible", bool(shown), time_in_recording=float(m))
        meshcat.SetProperty(f"/modes/c{i}/{other}", "visible", False, time_in_recording=float(m))

"""Meshcat replay of a scene's primitives (`primitives amp --show`): one second per
primitive, best first. The object (a box of the scene's size) moves with the primitive's
twist V* for that second, its pose integrated from the twist; manipulator forces are blue
arrows, environment forces yellow ones, and the contacts small spheres."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from planning.primitives.qp import Primitive
from systems.primitives.scene_files import LoadedScene
from systems.run_folder import make_run_folder
from systems.run_folder import write_replay as write_replay_html

FRAMES_PER_SECOND = 10
MANIPULATOR_COLOR = (0.1, 0.3, 0.95, 1.0)  # blue
ENVIRONMENT_COLOR = (1.0, 0.85, 0.0, 1.0)  # yellow
BOX_COLOR = (0.8, 0.3, 0.2, 0.6)


def skew(w: np.ndarray) -> np.ndarray:
    """[w]x, so that skew(w) @ p = w x p."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def twist_poses(twist: np.ndarray, times: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """(R(t), p(t)) of the body moved from the identity by the constant twist V = [v; w]
    (v: velocity of the body origin at t = 0; world frame): R(t) = exp([w]x t) and
    p(t) = exp([w]x t) ... integrated exactly as the screw motion x' = v + w x x."""
    from scipy.linalg import expm

    v, w = np.asarray(twist[:3], float), np.asarray(twist[3:], float)
    a = np.zeros((4, 4))
    a[:3, :3], a[:3, 3] = skew(w), v
    out = []
    for t in times:
        g = expm(a * t)
        out.append((g[:3, :3], g[:3, 3]))
    return out


def write_amp_replay(loaded: LoadedScene, primitives: list[Primitive], output_dir: Path
                     ) -> Path:
    """Writes `replay.html` of the (optimal) `primitives`; returns its path."""
    from pydrake.geometry import Box, Cylinder, Meshcat, MeshcatParams, Rgba, Sphere
    from pydrake.math import RigidTransform, RotationMatrix

    system, size = loaded.system, loaded.size
    meshcat = Meshcat(MeshcatParams(host="localhost"))
    scale = float(np.max(size))
    meshcat.SetCameraPose(scale * np.array([2.5, -3.5, 2.0]), np.zeros(3))
    meshcat.SetObject("/amp/box/body", Box(*size), Rgba(*BOX_COLOR))
    radius = 0.03 * scale
    points = np.asarray(system.points, float)
    for i, p in enumerate(points):
        meshcat.SetObject(f"/amp/box/contact_{i}", Sphere(radius), Rgba(0.1, 0.1, 0.1, 1))
        meshcat.SetTransform(f"/amp/box/contact_{i}", RigidTransform(p))
    kinds = [("manipulator", system.manipulator, MANIPULATOR_COLOR),
             ("environment", system.environment, ENVIRONMENT_COLOR)]
    for kind, idx, rgba in kinds:
        for j in range(len(idx)):
            meshcat.SetObject(f"/amp/forces/{kind}_{j}/shaft", Cylinder(0.5 * radius, 1.0),
                              Rgba(*rgba))
            meshcat.SetTransform(f"/amp/forces/{kind}_{j}/shaft", RigidTransform([0, 0, 0.5]))
    # Forces are drawn with m g as half the object's size.
    force_scale = 0.5 * scale / max(system.mass * float(np.linalg.norm(system.gravity)), 1e-9)
    meshcat.StartRecording(frames_per_second=FRAMES_PER_SECOND,
                           set_visualizations_while_recording=False)
    steps = np.arange(FRAMES_PER_SECOND + 1) / FRAMES_PER_SECOND
    for k, prim in enumerate(primitives):
        twist = np.nan_to_num(np.asarray(prim.object_velocity, float))
        for s, (rot, pos) in zip(steps, twist_poses(twist, steps), strict=True):
            t = k + min(s, 1.0 - 1e-3)  # the last frame of a second is just before the next
            pose = RigidTransform(RotationMatrix(rot), pos)
            meshcat.SetTransform("/amp/box", pose, time_in_recording=t)
            for kind, idx, _ in kinds:
                forces = (prim.manipulator_forces if kind == "manipulator"
                          else prim.environment_forces)
                for j, i in enumerate(idx):
                    _arrow(meshcat, f"/amp/forces/{kind}_{j}", rot @ points[i] + pos,
                           np.nan_to_num(np.asarray(forces[j], float)) * force_scale, t)
    folder = make_run_folder(Path(output_dir), f"amp-{loaded.scene.name}")
    return write_replay_html(meshcat, folder)


def _arrow(meshcat, path: str, start: np.ndarray, vector: np.ndarray, t: float) -> None:
    from pydrake.math import RigidTransform, RotationMatrix

    length = float(np.linalg.norm(vector))
    shown = length > 1e-6
    rot = RotationMatrix.MakeFromOneVector(vector if shown else [0, 0, 1.0], 2)
    meshcat.SetTransform(path, RigidTransform(rot, start), time_in_recording=t)
    meshcat.SetProperty(path, "scale", [1.0, 1.0, max(length, 1e-6)], time_in_recording=t)
    meshcat.SetProperty(path, "visible", bool(shown), time_in_recording=t)

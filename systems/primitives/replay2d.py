"""Meshcat replay and PNG of a 2D plan (`primitives plan2d --replay`), drawn as thesis
Figures 5-3 to 5-5: the object, the walls (and ground), finger contacts blue, environment
contacts yellow, the goal red. Top-down problems are drawn in the x-y plane seen from above;
vertical ones in the x-z plane seen from the front (the plan's y is up)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from systems.run_folder import write_replay

FINGER = (0.1, 0.3, 0.95, 1.0)  # blue
CONTACT = (1.0, 0.85, 0.0, 1.0)  # yellow
GOAL = (0.9, 0.1, 0.1, 0.35)  # red
OBJECT = (0.55, 0.55, 0.6, 1.0)
WALL = (0.3, 0.3, 0.3, 1.0)
FRAME_SECONDS = 0.04
MAX_SPHERES = 8


def _transform(vertical: bool, x: float, y: float, theta: float, z: float = 0.0):
    from pydrake.math import RigidTransform, RollPitchYaw

    if vertical:  # plan (x, y, theta) -> world (x, z = y), rotation about -y
        return RigidTransform(RollPitchYaw(0.0, -theta, 0.0), [x, z, y])
    return RigidTransform(RollPitchYaw(0.0, 0.0, theta), [x, y, z])


def write_plan_replay(plan: dict, folder: Path) -> Path:
    """Writes `folder/replay.html` of a `plan2d --json` plan; returns its path."""
    from pydrake.geometry import Box, Meshcat, MeshcatParams, Rgba, Sphere

    vertical = plan.get("kind") == "vertical"
    meshcat = Meshcat(MeshcatParams(host="localhost"))
    walls = np.array(plan["walls"], float).reshape(-1, 5)
    poses = np.array([p["pose"] for p in plan["path"]], float).reshape(-1, 3)
    pts = np.vstack([poses[:, :2], np.array([plan["goal"][:2], plan["start"][:2]])])
    centre = pts.mean(axis=0)
    span = float(np.ptp(pts, axis=0).max()) + 4.0
    if vertical:
        meshcat.SetCameraPose([centre[0], -1.5 * span, centre[1]], [centre[0], 0, centre[1]])
    else:
        meshcat.SetCameraPose([centre[0], centre[1] - 0.01, 1.5 * span],
                              [centre[0], centre[1], 0])
    thick = 0.2
    for i, (cx, cy, w, h, th) in enumerate(walls):
        meshcat.SetObject(f"/plan/walls/{i}", Box(w, thick, h) if vertical else Box(w, h, thick),
                          Rgba(*WALL))
        meshcat.SetTransform(f"/plan/walls/{i}", _transform(vertical, cx, cy, th))
    w, h = plan["object"]["size"]
    shape = Box(w, thick, h) if vertical else Box(w, h, thick)
    meshcat.SetObject("/plan/goal", shape, Rgba(*GOAL))
    meshcat.SetTransform("/plan/goal", _transform(vertical, *plan["goal"]))
    meshcat.SetObject("/plan/object", shape, Rgba(*OBJECT))
    r = 0.04 * max(w, h) + 0.02
    for kind, rgba in (("finger", FINGER), ("contact", CONTACT)):
        for j in range(MAX_SPHERES):
            meshcat.SetObject(f"/plan/{kind}/{j}", Sphere(r), Rgba(*rgba))
            meshcat.SetProperty(f"/plan/{kind}/{j}", "visible", False)
    meshcat.StartRecording(frames_per_second=1.0 / FRAME_SECONDS,
                           set_visualizations_while_recording=False)
    for k, p in enumerate(plan["path"]):
        t = k * FRAME_SECONDS
        meshcat.SetTransform("/plan/object", _transform(vertical, *p["pose"]),
                             time_in_recording=t)
        for kind, points in (("finger", p["fingers"]), ("contact", p["env_contacts"])):
            for j in range(MAX_SPHERES):
                shown = j < len(points)
                meshcat.SetProperty(f"/plan/{kind}/{j}", "visible", shown, time_in_recording=t)
                if shown:
                    meshcat.SetTransform(f"/plan/{kind}/{j}",
                                         _transform(vertical, *points[j], 0.0, -0.2 * thick
                                                    if vertical else 0.6 * thick),
                                         time_in_recording=t)
    return write_replay(meshcat, folder)


def write_plan_png(plan: dict, path: Path, every: int = 6) -> Path:
    """Writes a PNG of the plan: walls, every `every`-th object pose, fingers and contacts,
    the goal in red."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon

    from planning.primitives.collision2d import Rect

    fig, ax = plt.subplots(figsize=(7, 7))
    for wall in plan["walls"]:
        ax.add_patch(Polygon(Rect(*wall).corners(), closed=True, color=WALL[:3]))
    size = plan["object"]["size"]
    n = len(plan["path"])
    for k, p in enumerate(plan["path"]):
        if k % every and k != n - 1:
            continue
        shade = 0.3 + 0.6 * k / max(n - 1, 1)
        ax.add_patch(Polygon(Rect.at(p["pose"], size).corners(), closed=True, fill=False,
                             ec=(0.2, 0.2, shade), lw=0.6))
        for x, y in p["fingers"]:
            ax.plot(x, y, "o", color=FINGER[:3], ms=3)
        for x, y in p["env_contacts"]:
            ax.plot(x, y, "o", color=CONTACT[:3], ms=3)
    ax.add_patch(Polygon(Rect.at(plan["goal"], size).corners(), closed=True, fill=False,
                         ec="red", lw=1.5))
    ax.set_aspect("equal")
    ax.autoscale_view()
    state = "reached" if plan["success"] else "not reached"
    ax.set_title(f"{plan['problem']} seed {plan['seed']}: goal {state}, "
                 f"{plan['seconds']:.1f} s, {plan['nodes']} nodes")
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path

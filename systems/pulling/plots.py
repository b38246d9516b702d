"""Plots of a pulling run, saved in its run folder (matplotlib, no display needed):

- `bounds.png`: the angular-velocity bounds against the deviation angle at the pulled hole
  (as thesis Figure 2-3);
- `pull.png`: the pulled path, the region swept by the poses the bounds allow, and the
  simulated poses of the body (as thesis Figure 2-6).
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from planning.pulling.planner import ContactModel  # noqa: E402


def _outline(pose: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """The body's footprint rectangle at planar pose (x, y, yaw), closed (5, 2)."""
    corners = np.array([lower, [upper[0], lower[1]], upper, [lower[0], upper[1]], lower])
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return corners @ np.array([[c, s], [-s, c]]) + pose[:2]


def plot_bounds(model: ContactModel, hole: str, path: Path) -> None:
    """alpha-hat and beta-hat of the hole against the deviation (Figure 2-3)."""
    rho = np.linspace(-math.pi, math.pi, 400)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(np.degrees(rho), model.upper(rho), color="tab:orange", label="upper bound alpha")
    ax.plot(np.degrees(rho), model.lower(rho), color="tab:blue", label="lower bound beta")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("deviation from the stable configuration (deg)")
    ax.set_ylabel("d theta / d s (rad/m)")
    ax.set_title(f"Angular-velocity bounds when pulling at {hole}")
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_pull(
    trajectory: np.ndarray, points: np.ndarray, footprint: tuple[np.ndarray, np.ndarray],
    model: ContactModel | None, yaw_bounds: np.ndarray | None, goal: list[float], path: Path,
) -> None:
    """The planned path (red), the poses allowed by the bounds along it (black), the
    simulated poses (grey) and the goal (green) (Figure 2-6). `trajectory` rows are
    (x, y, yaw) of the body over time."""
    lower, upper = footprint
    fig, ax = plt.subplots(figsize=(6, 6))
    if model is not None and yaw_bounds is not None:
        for point, (lo, hi) in zip(points, yaw_bounds, strict=True):
            for yaw in np.linspace(lo, hi, 3):
                pose = model.pose_from_contact(point, yaw + model.cop_angle)
                ax.plot(*_outline(pose, lower, upper).T, color="k", lw=0.5, ls="--", alpha=0.5)
    step = max(1, len(trajectory) // 25)
    for pose in trajectory[::step]:
        ax.fill(*_outline(pose, lower, upper).T, color="0.5", alpha=0.25, lw=0)
    ax.plot(*_outline(trajectory[-1], lower, upper).T, color="0.2", lw=1.2, label="final pose")
    ax.plot(*points.T, "r--", lw=1.5, label="pulled path of the hole")
    if goal:
        goal_pose = np.array([goal[0], goal[1], math.radians(goal[2])])
        ax.plot(*_outline(goal_pose, lower, upper).T, color="tab:green", lw=1.5, label="goal")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)

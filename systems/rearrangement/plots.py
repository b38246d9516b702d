"""Plots of rearrangement problems and runs (matplotlib, no display needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Polygon, Rectangle  # noqa: E402

from planning.rearrangement.instance import Instance  # noqa: E402
from planning.rearrangement.shapes import corners  # noqa: E402


def draw_state(ax: plt.Axes, instance: Instance, state: np.ndarray, title: str) -> None:
    """Draws the blocks at `state`, their goals (dotted) and the workspace on `ax`."""
    ax.clear()
    goals = instance.objective.evaluate(state).goals
    for pose, goal, size, color in zip(state, goals, instance.sizes, instance.colors,
                                       strict=True):
        ax.add_patch(Polygon(corners(goal, size), fill=False, ls=":", ec=color))
        ax.add_patch(Polygon(corners(pose, size), fc=color, ec="k", alpha=0.8))
    for box, style in ((instance.bounds, "-"), (instance.in_bounds, "--")):
        ax.add_patch(Rectangle(box[0], *(box[1] - box[0]), fill=False, ls=style, ec="k"))
    pad = float(np.max(instance.sizes))  # blocks pushed past the workspace stay in view
    ax.set_xlim(instance.bounds[0, 0] - pad, instance.bounds[1, 0] + pad)
    ax.set_ylim(instance.bounds[0, 1] - pad, instance.bounds[1, 1] + pad)
    ax.set_aspect("equal")
    ax.set_title(title)


def plot_arrangement(instance: Instance, initial: np.ndarray, final: np.ndarray,
                     path: Path) -> None:
    """Writes the initial and final (true) states side by side, with the goals."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    for ax, state, title in zip(axes, (initial, final), ("initial", "final"), strict=True):
        at_goal = int(np.sum(instance.objective.evaluate(state).at_goal))
        draw_state(ax, instance, state, f"{title}: {at_goal}/{instance.num_objects} at goal")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_cost(times: np.ndarray, measured: np.ndarray, predicted: np.ndarray,
              path: Path) -> None:
    """Writes the measured cost-to-goal before each push and the planner's prediction of
    the cost after it, against simulated time."""
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(times, measured, ".-", label="measured, before the push")
    ax.plot(times, predicted, "x", ms=4, alpha=0.6, label="predicted by the planner, after it")
    ax.set_xlabel("simulated time (s)")
    ax.set_ylabel("cost-to-goal")
    ax.set_ylim(bottom=0.0)
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_at_goal(times: np.ndarray, true_count: np.ndarray, push_times: np.ndarray,
                 measured_count: np.ndarray, total: int, path: Path) -> None:
    """Writes the blocks at goal against simulated time: true (sampled) and as the
    controller measured them before each push."""
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(times, true_count, "-", label="true")
    ax.plot(push_times, measured_count, ".", ms=2, alpha=0.5,
            label="measured, before each push")
    ax.axhline(total, color="k", lw=0.8, ls=":")
    ax.set_xlabel("simulated time (s)")
    ax.set_ylabel("blocks at goal")
    ax.set_ylim(0, total + 1)
    ax.legend(loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)

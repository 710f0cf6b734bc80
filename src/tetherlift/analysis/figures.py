"""The figures of a run, matching the paper's Figs. 6-10.

* ``fig6_formation.png``: the formation (UAVs, their polygon, the payload) at snapshots, with
  the obstacles where they were at each snapshot, the UAVs' paths, and a red cross where each
  contact episode began (UAV-cylinder, UAV-UAV, cable-cylinder, payload-cylinder).
* ``fig7_polygon.png``: the UAVs' convex polygon at the snapshots and the payload's path.
* ``fig8_distances.png``: UAV distances d_ij (true) against the desired d_ij^d.
* ``fig9_tensions.png``: cable tension magnitudes, true and estimated.
* ``fig10_cost.png``: the cost J = J1 + J2, with J1 (of the estimated tensions), J2, and J2's
  spacing and obstacle parts (they rise when a potential activates).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle, Polygon

from tetherlift.analysis.contacts import contact_events
from tetherlift.analysis.geometry import convex_hull, pair_distances
from tetherlift.runlog import RunLog
from tetherlift.scenarios.config import Scenario

SNAPSHOTS = 8


def _save(fig, path: Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _snapshot_rows(log: RunLog) -> np.ndarray:
    planned = np.flatnonzero(log.planning)
    start = planned[0] if planned.size else 0
    return np.unique(np.linspace(start, len(log.time) - 1, SNAPSHOTS).round().astype(int))


def _plan_view(ax, log: RunLog, scenario: Scenario, with_obstacles: bool) -> None:
    rows = _snapshot_rows(log)
    colours = plt.cm.viridis(np.linspace(0.0, 1.0, len(rows)))
    for k, colour in zip(rows, colours, strict=True):
        xy = log.uav_pos[k, :, :2]
        hull = convex_hull(xy)
        ax.add_patch(Polygon(hull, closed=True, fill=False, ec=colour, lw=1.2))
        ax.plot(*xy.T, "o", color=colour, ms=4)
        ax.plot(*log.payload_pos[k, :2], "s", color=colour, ms=4)
        ax.annotate(f"{log.time[k]:.0f} s", xy[np.argmax(xy[:, 1])], fontsize=7, color=colour)
        if with_obstacles:
            for j, spec in enumerate(scenario.obstacles):
                centre = log.obstacle_center[k, j]
                ax.add_patch(Circle(centre, spec.radius, color=colour, alpha=0.25, lw=0))
    ax.plot(*scenario.goal[:2], "*", color="crimson", ms=12, label="target")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)


def plot_formation(log: RunLog, scenario: Scenario, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(6, 8))
    for i in range(log.uav_pos.shape[1]):
        ax.plot(log.uav_pos[:, i, 0], log.uav_pos[:, i, 1], lw=0.6, color="0.6")
    _plan_view(ax, log, scenario, with_obstacles=True)
    starts = np.array([e.xy for e in contact_events(log, scenario) if e.first]).reshape(-1, 2)
    if len(starts):
        ax.plot(*starts.T, "x", color="red", ms=8, mew=2, label=f"contacts ({len(starts)})")
        ax.legend(loc="lower right", fontsize=8)
    ax.set_title(f"{scenario.name}\nformation (o UAVs, squares payload), obstacles", fontsize=10)
    _save(fig, path)


def plot_polygon(log: RunLog, scenario: Scenario, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(6, 8))
    ax.plot(log.payload_pos[:, 0], log.payload_pos[:, 1], color="k", lw=1.0, label="payload")
    _plan_view(ax, log, scenario, with_obstacles=False)
    ax.legend(loc="lower right")
    ax.set_title(f"{scenario.name}\nthe UAVs' convex polygon and the payload", fontsize=10)
    _save(fig, path)


def plot_distances(log: RunLog, scenario: Scenario, path: Path) -> None:
    actual, pairs = pair_distances(log.uav_pos)
    desired, _ = pair_distances(log.ref_pos)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    colours = plt.cm.tab20(np.linspace(0.0, 1.0, len(pairs)))
    for p, (i, j) in enumerate(pairs):
        ax.plot(log.time, actual[:, p], color=colours[p], lw=1.0, label=f"d{i + 1}{j + 1}")
        ax.plot(log.time, desired[:, p], color=colours[p], lw=1.0, ls="--")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("distance [m]")
    ax.set_title("UAV distances d_ij (solid) and desired d_ij^d (dashed)")
    if len(pairs) <= 10:
        ax.legend(ncol=5, fontsize=7)
    ax.grid(alpha=0.3)
    _save(fig, path)


def plot_tensions(log: RunLog, scenario: Scenario, path: Path) -> None:
    true = np.linalg.norm(log.tension, axis=2)
    estimate = np.linalg.norm(log.tension_est, axis=2)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    colours = plt.cm.tab10(np.arange(true.shape[1]) % 10)
    for i in range(true.shape[1]):
        ax.plot(log.time, true[:, i], color=colours[i], lw=1.0, label=f"cable {i + 1}")
        ax.plot(log.time, estimate[:, i], color=colours[i], lw=0.8, ls="--")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tension [N]")
    ax.set_title("Cable tensions: true (solid) and estimated (dashed)")
    ax.legend(ncol=4, fontsize=7)
    ax.grid(alpha=0.3)
    _save(fig, path)


def plot_cost(log: RunLog, scenario: Scenario, path: Path) -> None:
    k = log.planning if log.planning.any() else np.ones_like(log.planning)
    t, j1, j2 = log.time[k], log.cost[k, 0], log.cost[k, 1]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    floor = 1e-6
    ax.semilogy(t, np.maximum(j1 + j2, floor), color="k", lw=1.4, label="J = J1 + J2")
    ax.semilogy(t, np.maximum(j1, floor), lw=1.0, label="J1 (estimated tensions) [N^2]")
    ax.semilogy(t, np.maximum(j2, floor), lw=1.0, label="J2 [m^2/s]")
    for part, label in ((2, "spacing"), (3, "obstacles")):
        ax.semilogy(t, np.maximum(log.cost[k, part], floor), lw=0.8, ls=":", label=f"J2, {label}")
    ax.set_xlabel("t [s]")
    ax.set_title("Planning cost")
    ax.legend(loc="lower left", fontsize=8)
    ax.grid(alpha=0.3, which="both")
    _save(fig, path)


FIGURES = {
    "fig6_formation.png": plot_formation,
    "fig7_polygon.png": plot_polygon,
    "fig8_distances.png": plot_distances,
    "fig9_tensions.png": plot_tensions,
    "fig10_cost.png": plot_cost,
}


def write_figures(log: RunLog, scenario: Scenario, out_dir: Path) -> list[Path]:
    """Write every figure into ``out_dir``; returns their paths."""
    paths = []
    for name, plot in FIGURES.items():
        path = out_dir / name
        plot(log, scenario, path)
        paths.append(path)
    return paths

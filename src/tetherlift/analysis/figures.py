"""The figures of a run, matching the paper's Figs. 6-10.

* ``fig6_formation.png``: the formation (UAVs, their polygon, the payload) at snapshots, with
  the obstacles where they were at each snapshot, the UAVs' tracks, and a red cross where each
  contact episode began (UAV-cylinder, UAV-UAV, cable-cylinder, payload-cylinder). A colour
  bar gives each snapshot's time; the times are also written where they do not crowd.
* ``fig7_polygon.png``: the UAVs' convex polygon at the snapshots and the payload's path.
  Both plan views keep their legend below the axes, over nothing drawn.
* ``fig8_distances.png``: UAV distances d_ij (true) against the desired d_ij^d.
* ``fig9_tensions.png``: cable tension magnitudes, true (wide, pale) and estimated (dashed
  on top), so that an accurate estimate does not hide the truth.
* ``fig10_cost.png``: J1 [N^2] (of the estimated tensions, and of the true ones) on one axis;
  J2 [m^2/s] and its spacing and obstacle parts (they rise when a potential activates) on
  another; a term that stays zero (a planner that does not report it) is named, not drawn.
* ``fig11_power.png``: each UAV's rotor power (W) and the usable energy left in its battery
  (Wh), with the team's endurance (:mod:`tetherlift.analysis.endurance`).

The figures scale with the team: past ``MAX_LINES`` pairs or cables, Figs. 8 and 9 draw the
spread over the team (its median, the 10-90 % band and the extremes) instead of one line
each, and Fig. 8 adds the closest pair; no legend has more than ten entries. Time series are
drawn at ``MAX_POINTS`` samples at most (a figure has fewer pixels).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon
from scipy.integrate import cumulative_trapezoid

from tetherlift.analysis.contacts import contact_events
from tetherlift.analysis.endurance import (
    BATTERY_RESERVE,
    airframe_energy,
    endurance_metrics,
    power_w,
)
from tetherlift.analysis.geometry import convex_hull, pair_distance_percentiles, pair_distances
from tetherlift.contracts import CostTerm
from tetherlift.measures import tension_j1
from tetherlift.outputs import atomic_path
from tetherlift.runlog import RunLog
from tetherlift.scenarios.config import Scenario

SNAPSHOTS = 8
MAX_LINES = 10  # one line per pair or cable up to this many, then the team's spread
MAX_POINTS = 2000  # time samples drawn per series at most
LABEL_GAP = 0.06  # a snapshot's time label needs this share of the plan's span to the others


def save_figure(fig: Figure, path: Path) -> None:
    """Write ``fig`` to ``path`` (tight, 120 dpi), atomically, and close it."""
    fig.tight_layout()
    with atomic_path(path) as temporary:
        fig.savefig(temporary, dpi=120)
    plt.close(fig)


def _snapshot_rows(log: RunLog) -> np.ndarray:
    planned = np.flatnonzero(log.planning)
    start = planned[0] if planned.size else 0
    return np.unique(np.linspace(start, len(log.time) - 1, SNAPSHOTS).round().astype(int))


def _plan_view(ax, log: RunLog, scenario: Scenario, with_obstacles: bool) -> None:
    """The snapshots in plan view, each coloured by its time (a colour bar says which), the
    times written where they do not crowd each other, and the target."""
    rows = _snapshot_rows(log)
    times = log.time[rows]
    norm = Normalize(float(times[0]), float(max(times[-1], times[0] + 1e-9)))
    cmap = plt.cm.viridis
    anchors = []
    span = np.ptp(log.uav_pos[rows, :, :2].reshape(-1, 2), axis=0).max() + 1e-9
    for k, t in zip(rows, times, strict=True):
        colour = cmap(norm(t))
        xy = log.uav_pos[k, :, :2]
        hull = convex_hull(xy)
        ax.add_patch(Polygon(hull, closed=True, fill=False, ec=colour, lw=1.2))
        ax.plot(*xy.T, "o", color=colour, ms=4)
        ax.plot(*log.payload_pos[k, :2], "s", color=colour, ms=4)
        anchor = xy[np.argmax(xy[:, 1])]
        if all(np.linalg.norm(anchor - a) > LABEL_GAP * span for a in anchors):
            anchors.append(anchor)  # a snapshot too close to a labelled one: its colour says
            ax.annotate(f"{t:.0f} s", anchor, fontsize=7, color=colour)
        if with_obstacles:
            for j, spec in enumerate(scenario.obstacles):
                centre = log.obstacle_center[k, j]
                ax.add_patch(Circle(centre, spec.radius, color=colour, alpha=0.25, lw=0))
    ax.plot(*scenario.goal[:2], "*", color="crimson", ms=12, label="target")
    what = "snapshots: polygon, UAVs, payload" + (", cylinders" if with_obstacles else "")
    bar = ax.figure.colorbar(ScalarMappable(norm, cmap), ax=ax, shrink=0.6, pad=0.02)
    bar.set_label(f"time [s] ({what})", fontsize=8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)


def _legend_below(ax) -> None:
    """The axes' legend under them, where it covers nothing drawn."""
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=3, fontsize=8)


def plot_formation(log: RunLog, scenario: Scenario) -> Figure:
    fig, ax = plt.subplots(figsize=(6.5, 8.5))
    paths = log.uav_pos[_drawn_rows(log), :, :2]
    tracks = ax.plot(paths[..., 0], paths[..., 1], lw=0.6, color="0.6")
    tracks[0].set_label("UAV tracks")
    _plan_view(ax, log, scenario, with_obstacles=True)
    starts = np.array([e.xy for e in contact_events(log, scenario) if e.first]).reshape(-1, 2)
    if len(starts):
        ax.plot(*starts.T, "x", color="red", ms=8, mew=2, label=f"contacts ({len(starts)})")
    _legend_below(ax)
    ax.set_title(f"{scenario.name}\nformation (o UAVs, squares payload), obstacles", fontsize=10)
    return fig


def plot_polygon(log: RunLog, scenario: Scenario) -> Figure:
    fig, ax = plt.subplots(figsize=(6.5, 8.5))
    path_xy = log.payload_pos[_drawn_rows(log), :2]
    ax.plot(*path_xy.T, color="k", lw=1.0, label="payload's path")
    _plan_view(ax, log, scenario, with_obstacles=False)
    _legend_below(ax)
    ax.set_title(f"{scenario.name}\nthe UAVs' convex polygon and the payload", fontsize=10)
    return fig


def _drawn_rows(log: RunLog, keep: np.ndarray | None = None) -> np.ndarray:
    """At most MAX_POINTS evenly spaced rows (of those ``keep`` selects), the last included."""
    rows = np.arange(len(log.time)) if keep is None else np.flatnonzero(keep)
    if len(rows) <= MAX_POINTS:
        return rows
    return rows[np.unique(np.linspace(0, len(rows) - 1, MAX_POINTS).round().astype(int))]


ENVELOPE = [0, 10, 50, 90, 100]  # percentiles drawn: extremes, band, median


def envelope(ax, t: np.ndarray, spread: np.ndarray, colour, label: str, ls: str = "-") -> None:
    """A team's spread over time, ``spread`` (5, K) the ENVELOPE percentiles: median,
    10-90 % band, extremes."""
    low, p10, median, p90, high = spread
    ax.fill_between(t, p10, p90, color=colour, alpha=0.3 if ls == "-" else 0.15, lw=0)
    ax.plot(t, median, color=colour, lw=1.2, ls=ls, label=f"{label}: median, 10-90 %")
    ax.plot(t, low, color=colour, lw=0.6, ls=ls, alpha=0.7)
    ax.plot(t, high, color=colour, lw=0.6, ls=ls, alpha=0.7, label=f"{label}: min and max")


def plot_distances(log: RunLog, scenario: Scenario) -> Figure:
    rows = _drawn_rows(log)
    t, uav, ref = log.time[rows], log.uav_pos[rows], log.ref_pos[rows]
    n = uav.shape[1]
    pair_count = n * (n - 1) // 2
    fig, ax = plt.subplots(figsize=(8, 4.5))
    if pair_count <= MAX_LINES:
        (actual, pairs), (desired, _) = pair_distances(uav), pair_distances(ref)
        colours = plt.cm.tab10(np.arange(pair_count) % 10)
        for p, (i, j) in enumerate(pairs):
            ax.plot(t, actual[:, p], color=colours[p], lw=1.0, label=f"d{i + 1},{j + 1}")
            ax.plot(t, desired[:, p], color=colours[p], lw=1.0, ls="--")
        title = "UAV distances d_ij (solid) and desired d_ij^d (dashed)"
    else:
        actual = pair_distance_percentiles(uav, ENVELOPE)
        envelope(ax, t, actual, "tab:blue", "d_ij")
        desired = pair_distance_percentiles(ref, ENVELOPE)
        envelope(ax, t, desired, "tab:orange", "d_ij^d", ls="--")
        ax.plot(t, actual[0], color="crimson", lw=1.0, label="closest pair")
        touch = 2.0 * scenario.airframe_array("body_radius").min()
        ax.axhline(touch, color="k", lw=0.8, ls=":", label="the smallest bodies touch")
        ax.set_yscale("log")
        title = f"Distances of the {pair_count} UAV pairs (true solid, desired dashed)"
    ax.set_xlabel("t [s]")
    ax.set_ylabel("distance [m]")
    ax.set_title(title)
    ax.legend(ncol=5 if pair_count <= MAX_LINES else 2, fontsize=7)
    ax.grid(alpha=0.3)
    return fig


def plot_tensions(log: RunLog, scenario: Scenario) -> Figure:
    rows = _drawn_rows(log)
    t = log.time[rows]
    true = np.linalg.norm(log.tension[rows], axis=2)
    estimate = np.linalg.norm(log.tension_est[rows], axis=2)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    n = true.shape[1]
    if n <= MAX_LINES:
        colours = plt.cm.tab10(np.arange(n) % 10)
        for i in range(n):  # the truth wide and pale under the estimate, both visible
            ax.plot(t, true[:, i], color=colours[i], lw=3.0, alpha=0.35, label=f"cable {i + 1}")
            ax.plot(t, estimate[:, i], color=colours[i], lw=0.9, ls="--")
        title = "Cable tensions: true (wide, pale) and estimated (dashed)"
    else:
        envelope(ax, t, np.percentile(true, ENVELOPE, axis=1), "tab:blue", "true")
        envelope(
            ax, t, np.percentile(estimate, ENVELOPE, axis=1), "tab:orange", "estimated", ls="--"
        )
        title = f"Tensions of the {n} cables: true (solid) and estimated (dashed)"
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tension [N]")
    ax.set_title(title)
    ax.legend(ncol=4 if n <= MAX_LINES else 2, fontsize=7)
    ax.grid(alpha=0.3)
    return fig


def plot_cost(log: RunLog, scenario: Scenario) -> Figure:
    rows = _drawn_rows(log, log.planning if log.planning.any() else None)
    t, cost = log.time[rows], log.cost[rows]
    gamma = np.linalg.norm(log.tension[rows], axis=2)
    j1_true = tension_j1(gamma)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    j1_est = cost[:, CostTerm.J1_EST]
    j1_top = max(float(np.max(j1_est, initial=0.0)), float(np.max(j1_true, initial=0.0)))
    floor = 1e-7 * max(j1_top, 1e-12)  # seven decades shown
    if np.any(j1_est > 0.0):  # a planner that balances no estimate reports none
        top.semilogy(t, np.maximum(j1_est, floor), lw=1.0, label="J1 of the estimated tensions")
    top.semilogy(t, np.maximum(j1_true, floor), lw=0.8, ls="--", label="J1 of the true tensions")
    top.set_ylabel("J1 [N^2]")
    top.set_title("Planning cost: tension sharing J1 (top), formation J2 (bottom)")
    floor = 1e-7 * max(float(np.max(cost[:, CostTerm.J2], initial=0.0)), 1e-12)
    bottom.semilogy(t, np.maximum(cost[:, CostTerm.J2], floor), color="k", lw=1.2, label="J2")
    parts = (
        (CostTerm.J2_SPACING, "spacing"),
        (CostTerm.J2_OBSTACLES, "obstacles"),
        (CostTerm.J2_TARGET, "target"),
    )
    silent = []  # terms this planner does not report, or that stayed zero: named, not drawn
    for part, label in parts:
        if not np.any(cost[:, part] > 0.0):
            silent.append(label)
            continue
        bottom.semilogy(t, np.maximum(cost[:, part], floor), lw=0.8, ls=":", label=f"J2, {label}")
    if silent:
        note = f"zero throughout (not drawn): {', '.join(silent)}"
        bottom.text(0.01, 0.03, note, transform=bottom.transAxes, fontsize=8, color="0.3")
    bottom.set_ylabel("J2 [m^2/s]")
    bottom.set_xlabel("t [s]")
    for ax in (top, bottom):
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(alpha=0.3, which="both")
    return fig


def plot_power(log: RunLog, scenario: Scenario) -> Figure:
    rows = _drawn_rows(log)
    t = log.time[rows]
    power = power_w(log, scenario)
    _, battery, _ = airframe_energy(scenario)
    used_wh = cumulative_trapezoid(power, log.time, axis=0, initial=0.0) / 3600.0
    left = battery * (1.0 - BATTERY_RESERVE) - used_wh  # (K, n) Wh
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    n = power.shape[1]
    if n <= MAX_LINES:
        colours = plt.cm.tab10(np.arange(n) % 10)
        for i in range(n):
            top.plot(t, power[rows, i], color=colours[i], lw=0.9, label=f"UAV {i + 1}")
            bottom.plot(t, left[rows, i], color=colours[i], lw=0.9)
    else:
        envelope(top, t, np.percentile(power[rows], ENVELOPE, axis=1), "tab:blue", "UAVs")
        envelope(bottom, t, np.percentile(left[rows], ENVELOPE, axis=1), "tab:blue", "UAVs")
    team = endurance_metrics(log, scenario)["team_endurance_s"]
    told = "-" if team is None else f"{team / 60.0:.1f} min more at the mean power"
    top.set_title(f"Rotor power and usable energy left (team endurance: {told})")
    top.set_ylabel("power [W]")
    bottom.set_ylabel("usable energy left [Wh]")
    bottom.set_xlabel("t [s]")
    top.legend(ncol=4 if n <= MAX_LINES else 2, fontsize=7)
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    return fig


FIGURES = {
    "fig6_formation.png": plot_formation,
    "fig7_polygon.png": plot_polygon,
    "fig8_distances.png": plot_distances,
    "fig9_tensions.png": plot_tensions,
    "fig10_cost.png": plot_cost,
    "fig11_power.png": plot_power,
}


def write_figures(log: RunLog, scenario: Scenario, out_dir: Path) -> list[Path]:
    """Write every figure into ``out_dir``; returns their paths."""
    paths = []
    for name, plot in FIGURES.items():
        path = out_dir / name
        save_figure(plot(log, scenario), path)
        paths.append(path)
    return paths

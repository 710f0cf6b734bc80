"""An animation of a run: the plan view beside the altitudes and the tensions over time.

Left, from above: the UAVs, their polygon, the cables coloured by tension (the colour bar
gives newtons), the payload, the cylinders where they are, the target, and red crosses where
anything is in contact at the frame's sample (see
:func:`tetherlift.analysis.contacts.contact_events`). Right, against time with a cursor at the
frame: the UAVs' and the payload's altitude, and the cable tensions (one line per cable up to
ten, the team's spread past that). The frame follows everything, moving cylinders included.

Written as a GIF with matplotlib's Pillow writer (Pillow comes with matplotlib). The run is
sped up so the animation has at most ``max_frames`` frames.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.collections import LineCollection
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Polygon

from tetherlift.analysis.contacts import contact_events
from tetherlift.analysis.figures import MAX_LINES
from tetherlift.analysis.geometry import convex_hull
from tetherlift.runlog import RunLog
from tetherlift.scenarios.config import Scenario


def _plan_limits(log: RunLog, scenario: Scenario, rows: np.ndarray):
    radius = np.array([o.radius for o in scenario.obstacles]).reshape(1, -1, 1)
    cylinders = log.obstacle_center[rows]  # where the cylinders are in the frames drawn
    everything = np.concatenate(
        [
            log.uav_pos[:, :, :2].reshape(-1, 2),
            log.payload_pos[:, :2],
            [scenario.goal[:2]],
            (cylinders - radius).reshape(-1, 2),
            (cylinders + radius).reshape(-1, 2),
        ]
    )
    margin = 0.1 * np.ptp(everything, axis=0).max()
    return everything.min(axis=0) - margin, everything.max(axis=0) + margin


def _series(ax, t, values, colour, label):
    """One line per column up to MAX_LINES, else the median and the extremes."""
    if values.shape[1] <= MAX_LINES:
        ax.plot(t, values, color=colour, lw=0.8, alpha=0.8)
    else:
        ax.fill_between(t, values.min(axis=1), values.max(axis=1), color=colour, alpha=0.25)
        ax.plot(t, np.median(values, axis=1), color=colour, lw=1.0)
    return Line2D([], [], color=colour, label=label)


class PlanView:
    """The plan view of the tethered system on ``ax``, from above: the target, the cylinders,
    the UAVs and their polygon, the cables coloured by tension (a colour bar in newtons up to
    ``highest_N``), the payload, red crosses at contacts; :meth:`draw` puts it at one moment.
    The animation draws its frames with it, the learning environment its ``rgb_array``."""

    def __init__(self, ax, scenario: Scenario, low, high, highest_N: float) -> None:
        ax.set_xlim(low[0], high[0])
        ax.set_ylim(low[1], high[1])
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.plot(*scenario.goal[:2], "*", color="crimson", ms=12, label="target")
        self.scenario = scenario
        self.circles = [
            ax.add_patch(Circle((0.0, 0.0), o.radius, color="0.5", alpha=0.5))
            for o in scenario.obstacles
        ]
        self.hull = ax.add_patch(Polygon(np.zeros((3, 2)), closed=True, fill=False, ec="tab:blue"))
        self.cables = LineCollection([], cmap="plasma", norm=plt.Normalize(0.0, highest_N), lw=1.6)
        ax.add_collection(self.cables)
        ax.figure.colorbar(self.cables, ax=ax, shrink=0.6, label="cable tension [N]")
        (self.uavs,) = ax.plot([], [], "o", color="tab:blue", ms=5, label="UAVs")
        (self.payload,) = ax.plot([], [], "s", color="k", ms=5, label="payload")
        (self.contacts,) = ax.plot([], [], "x", color="red", ms=9, mew=2, label="contact")
        ax.legend(loc="upper left", fontsize=7)
        self.title = ax.set_title("")

    def draw(self, time_s, uav_xy, payload_xy, centres, tension_N, cut, contact_xy) -> list:
        """The view at ``time_s`` (s): UAVs (n, 2) m, the payload (2,) m, the cylinders' centres
        (m, 2) m, each cable's tension (n,) N and whether it is cut (n,), contacts (k, 2) m;
        returns the artists it changed."""
        for circle, centre in zip(self.circles, centres, strict=True):
            circle.center = centre
        self.hull.set_xy(convex_hull(uav_xy))
        live = ~np.asarray(cut, dtype=bool)
        self.cables.set_segments([np.stack([p, payload_xy]) for p in uav_xy[live]])
        self.cables.set_array(np.asarray(tension_N)[live])
        self.uavs.set_data(uav_xy[:, 0], uav_xy[:, 1])
        self.payload.set_data([payload_xy[0]], [payload_xy[1]])
        marks = np.asarray(contact_xy, dtype=float).reshape(-1, 2)
        self.contacts.set_data(marks[:, 0], marks[:, 1])
        touching = f"  {len(marks)} in contact" if len(marks) else ""
        self.title.set_text(f"{self.scenario.name}  t = {time_s:5.1f} s{touching}")
        return [*self.circles, self.hull, self.cables, self.uavs, self.payload, self.contacts]


def write_animation(
    log: RunLog, scenario: Scenario, path: Path, fps: int = 12, max_frames: int = 120
) -> Path:
    """Write the animation to ``path`` (a .gif); returns the path."""
    rows = np.unique(np.linspace(0, len(log.time) - 1, max_frames).round().astype(int))
    xy = log.uav_pos[:, :, :2]
    tension = np.linalg.norm(log.tension, axis=2)
    highest = max(float(tension.max()), 1e-9)
    fig = plt.figure(figsize=(11, 6), dpi=80)
    grid = fig.add_gridspec(2, 2, width_ratios=[1.2, 1.0])
    ax = fig.add_subplot(grid[:, 0])
    altitude_ax = fig.add_subplot(grid[0, 1])
    tension_ax = fig.add_subplot(grid[1, 1], sharex=altitude_ax)
    low, high = _plan_limits(log, scenario, rows)
    view = PlanView(ax, scenario, low, high, highest)
    at_sample: dict[int, list] = {}
    for event in contact_events(log, scenario):
        at_sample.setdefault(event.sample, []).append(event.xy)

    t = log.time
    handles = [
        _series(altitude_ax, t, log.uav_pos[:, :, 2], "tab:blue", "UAVs"),
        _series(altitude_ax, t, log.payload_pos[:, 2:], "k", "payload"),
    ]
    altitude_ax.legend(handles=handles, loc="lower right", fontsize=7)
    altitude_ax.set_ylabel("altitude [m]")
    handles = [_series(tension_ax, t, tension, "tab:red", "true")]
    handles.append(
        _series(tension_ax, t, np.linalg.norm(log.tension_est, axis=2), "tab:green", "estimated")
    )
    tension_ax.legend(handles=handles, loc="upper right", fontsize=7)
    tension_ax.set_ylabel("tension [N]")
    tension_ax.set_xlabel("t [s]")
    cursors = [a.axvline(t[0], color="0.3", lw=0.8) for a in (altitude_ax, tension_ax)]
    for a in (altitude_ax, tension_ax):
        a.grid(alpha=0.3)
    fig.tight_layout()

    def draw(k):
        marks = at_sample.get(k, [])
        changed = view.draw(
            t[k],
            xy[k],
            log.payload_pos[k, :2],
            log.obstacle_center[k],
            tension[k],
            log.cable_cut[k],
            marks,
        )
        for cursor in cursors:
            cursor.set_xdata([t[k], t[k]])
        return [*changed, *cursors, view.title]

    animation = FuncAnimation(fig, draw, frames=rows, blit=False)
    animation.save(path, writer=PillowWriter(fps=fps))
    plt.close(fig)
    return path

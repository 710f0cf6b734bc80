"""A top-down animation of a run: UAVs, their polygon, the cables, the payload, obstacles,
and red crosses where anything is in contact at the frame's sample (see
:func:`tetherlift.analysis.contacts.contact_events`).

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
from matplotlib.patches import Circle, Polygon

from tetherlift.analysis.contacts import contact_events
from tetherlift.analysis.geometry import convex_hull
from tetherlift.runlog import RunLog
from tetherlift.scenarios.config import Scenario


def write_animation(
    log: RunLog, scenario: Scenario, path: Path, fps: int = 12, max_frames: int = 120
) -> Path:
    """Write the animation to ``path`` (a .gif); returns the path."""
    rows = np.unique(np.linspace(0, len(log.time) - 1, max_frames).round().astype(int))
    xy = log.uav_pos[:, :, :2]
    radius = np.array([o.radius for o in scenario.obstacles]).reshape(1, -1, 1)
    cylinders = log.obstacle_center[rows]  # where the cylinders are in the frames drawn
    everything = np.concatenate(
        [
            xy.reshape(-1, 2),
            log.payload_pos[:, :2],
            [scenario.goal[:2]],
            (cylinders - radius).reshape(-1, 2),
            (cylinders + radius).reshape(-1, 2),
        ]
    )
    margin = 0.1 * np.ptp(everything, axis=0).max()
    low, high = everything.min(axis=0) - margin, everything.max(axis=0) + margin
    width, height = high - low
    scale = 7.0 / max(width, height)
    fig, ax = plt.subplots(figsize=(max(3.5, width * scale + 1.0), max(3.5, height * scale + 0.8)))
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.plot(*scenario.goal[:2], "*", color="crimson", ms=12)
    circles = [
        ax.add_patch(Circle(log.obstacle_center[0, k], o.radius, color="0.5", alpha=0.5))
        for k, o in enumerate(scenario.obstacles)
    ]
    hull = ax.add_patch(Polygon(np.zeros((3, 2)), closed=True, fill=False, ec="tab:blue"))
    cables = [ax.plot([], [], color="0.3", lw=0.7)[0] for _ in range(xy.shape[1])]
    (uavs,) = ax.plot([], [], "o", color="tab:blue", ms=5)
    (payload,) = ax.plot([], [], "s", color="k", ms=5)
    (contacts,) = ax.plot([], [], "x", color="red", ms=9, mew=2)
    at_sample: dict[int, list] = {}
    for event in contact_events(log, scenario):
        at_sample.setdefault(event.sample, []).append(event.xy)
    title = ax.set_title("")

    def draw(k):
        for circle, centre in zip(circles, log.obstacle_center[k], strict=True):
            circle.center = centre
        hull.set_xy(convex_hull(xy[k]))
        for cable, p in zip(cables, xy[k], strict=True):
            cable.set_data([p[0], log.payload_pos[k, 0]], [p[1], log.payload_pos[k, 1]])
        uavs.set_data(xy[k, :, 0], xy[k, :, 1])
        payload.set_data([log.payload_pos[k, 0]], [log.payload_pos[k, 1]])
        marks = np.array(at_sample.get(k, [])).reshape(-1, 2)
        contacts.set_data(marks[:, 0], marks[:, 1])
        touching = f"  {len(marks)} in contact" if len(marks) else ""
        title.set_text(f"{scenario.name}  t = {log.time[k]:5.1f} s{touching}")
        return [*circles, hull, *cables, uavs, payload, contacts, title]

    animation = FuncAnimation(fig, draw, frames=rows, blit=False)
    animation.save(path, writer=PillowWriter(fps=fps))
    plt.close(fig)
    return path

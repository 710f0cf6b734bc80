"""Where the cylinders are: vertical obstacles that move on waypoints.

A cylinder's centre follows its waypoints piecewise linearly, holds the first one before the
first time, and drifts at its ``velocity`` after the last one. The simulator moves its
cylinders with these kernels, and a team that is told the cylinders' tracks (a flight over
MAVLink) places them with the same ones: knowledge of the obstacles, not of the payload.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from tetherlift.jit import kernel


@kernel
def _waypoint_segment(t, a, b, wp_time):
    """Where time ``t`` falls among one cylinder's waypoints ``a..b``: returns ``(j, s)`` with
    ``j = -1`` before the first time, ``j = b`` from the last one on, else the segment
    ``[j, j + 1]`` and the fraction ``s`` along it. A single waypoint counts as the last."""
    if t >= wp_time[b]:
        return b, 0.0
    if t <= wp_time[a]:
        return -1, 0.0
    j = a
    while wp_time[j + 1] < t:
        j += 1
    return j, (t - wp_time[j]) / (wp_time[j + 1] - wp_time[j])


@kernel
def obstacle_centers(t, wp_start, wp_time, wp_xy, velocity, out):
    """Write every cylinder's centre (m, 2) in m at time ``t`` (s) into ``out``."""
    for k in range(out.shape[0]):
        a = wp_start[k]
        b = wp_start[k + 1] - 1
        j, s = _waypoint_segment(t, a, b, wp_time)
        for c in range(2):
            if j < 0:
                out[k, c] = wp_xy[a, c]
            elif j == b:
                out[k, c] = wp_xy[b, c] + velocity[k, c] * (t - wp_time[b])
            else:
                out[k, c] = wp_xy[j, c] + s * (wp_xy[j + 1, c] - wp_xy[j, c])


@kernel
def obstacle_velocities(t, wp_start, wp_time, wp_xy, velocity, out):
    """Write every cylinder's velocity (m, 2) in m/s at time ``t`` (s) into ``out``."""
    for k in range(out.shape[0]):
        a = wp_start[k]
        b = wp_start[k + 1] - 1
        j, _ = _waypoint_segment(t, a, b, wp_time)
        for c in range(2):
            if j < 0:
                out[k, c] = 0.0
            elif j == b:
                out[k, c] = velocity[k, c]
            else:
                out[k, c] = (wp_xy[j + 1, c] - wp_xy[j, c]) / (wp_time[j + 1] - wp_time[j])


class Track(NamedTuple):
    """One cylinder's waypoints (k, 2) m at ``times`` (k,) s, then its ``velocity`` (2,) m/s."""

    waypoints: np.ndarray
    times: np.ndarray
    velocity: np.ndarray


class CylinderTracks(NamedTuple):
    """Every cylinder's waypoints packed as :func:`obstacle_centers` reads them."""

    start: np.ndarray  # (m + 1,) int64, cylinder k owns rows [start[k], start[k + 1])
    time: np.ndarray  # (rows,) s
    xy: np.ndarray  # (rows, 2) m
    velocity: np.ndarray  # (m, 2) m/s, after the last waypoint

    @classmethod
    def of(cls, cylinders) -> CylinderTracks:
        """The tracks of these cylinders, each with ``waypoints`` (k, 2) m, ``times`` (k,) s
        and ``velocity`` (2,) m/s (the simulator's :class:`~tetherlift.sim.params.Cylinder`
        s)."""
        start = np.zeros(len(cylinders) + 1, dtype=np.int64)
        for k, c in enumerate(cylinders):
            start[k + 1] = start[k] + len(c.times)
        time = np.concatenate([c.times for c in cylinders]) if cylinders else np.zeros(0)
        xy = np.concatenate([c.waypoints for c in cylinders]) if cylinders else np.zeros((0, 2))
        velocity = np.array([c.velocity for c in cylinders], dtype=float).reshape(-1, 2)
        return cls(
            start,
            np.ascontiguousarray(time, dtype=float),
            np.ascontiguousarray(xy, dtype=float),
            velocity,
        )

    @classmethod
    def from_specs(cls, specs) -> CylinderTracks:
        """The tracks of a scenario's ``obstacles`` (a centre at t = 0, or waypoints at
        times; what the team is told of them)."""
        tracks = [
            Track(
                np.array(o.waypoints if o.waypoints else [o.center], dtype=float).reshape(-1, 2),
                np.array(o.times if o.waypoints else [0.0], dtype=float),
                np.array(o.velocity, dtype=float),
            )
            for o in specs
        ]
        return cls.of(tracks)

    def centers(self, t_s: float, out: np.ndarray) -> np.ndarray:
        """Every cylinder's centre at ``t_s`` into ``out`` (m, 2) m; returns it."""
        obstacle_centers(t_s, *self, out)
        return out

    def velocities(self, t_s: float, out: np.ndarray) -> np.ndarray:
        """Every cylinder's velocity at ``t_s`` into ``out`` (m, 2) m/s; returns it."""
        obstacle_velocities(t_s, *self, out)
        return out

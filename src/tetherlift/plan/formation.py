"""The start formation as the planner sees it: each pair's spacing band and the ring of UAVs.

Both are read off the start positions (m) once, when the planner is set up
(:func:`tetherlift.plan.gains.make_planner_params`).
"""

from __future__ import annotations

import numpy as np

from tetherlift.errors import ConfigError


def spacing_bands(gains, body_radius, start_positions) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Each pair's band edges (n, n) m for the :class:`~tetherlift.plan.gains.PlannerGains`
    ``gains``: the configured ones, or fractions of the start distances; a lower edge that
    does not clear the two bodies is moved halfway between contact and the start distance.
    Returns the edges and a notice per adapted pair."""
    p = np.asarray(start_positions, dtype=float)
    radius = np.asarray(body_radius, dtype=float)
    d = np.linalg.norm(p[:, None, :] - p[None, :, :], axis=2)
    lo = gains.spacing_min_fraction * d if gains.spacing_min_m is None else gains.spacing_min_m
    hi = gains.spacing_max_fraction * d if gains.spacing_max_m is None else gains.spacing_max_m
    lo = np.broadcast_to(np.asarray(lo, dtype=float), d.shape).copy()
    hi = np.broadcast_to(np.asarray(hi, dtype=float), d.shape).copy()
    contact = radius[:, None] + radius[None, :]
    notices = []
    n = len(radius)
    for i in range(n):
        for j in range(i + 1, n):
            if lo[i, j] > contact[i, j] and hi[i, j] > max(lo[i, j], d[i, j]):
                continue
            if d[i, j] <= contact[i, j]:
                raise ConfigError(
                    f"uavs: UAVs {i + 1} and {j + 1} start {d[i, j]:.3f} m apart, their bodies "
                    f"overlap (contact at {contact[i, j]:.3f} m)"
                )
            new_lo = min(max(lo[i, j], contact[i, j] + 0.5 * (d[i, j] - contact[i, j])), d[i, j])
            new_hi = max(hi[i, j], d[i, j] * gains.spacing_max_fraction)
            notices.append(
                f"planner: the spacing band of UAVs {i + 1} and {j + 1} "
                f"[{lo[i, j]:.3f}, {hi[i, j]:.3f}] m does not fit their start distance "
                f"{d[i, j]:.3f} m and body contact {contact[i, j]:.3f} m; flying "
                f"[{new_lo:.3f}, {new_hi:.3f}] m"
            )
            lo[i, j] = lo[j, i] = new_lo
            hi[i, j] = hi[j, i] = new_hi
    return lo, hi, notices


def start_ring(start_positions) -> tuple[np.ndarray, float]:
    """The UAVs in counter-clockwise order about the start's xy centroid, as each one's next
    (n,), and the ring polygon's inradius (m): the least distance from the centroid to an
    edge's line, 0 when the ring has no interior (fewer than three UAVs, or a line)."""
    centred = np.asarray(start_positions, dtype=float)[:, :2]
    centred = centred - centred.mean(axis=0)
    order = np.argsort(np.arctan2(centred[:, 1], centred[:, 0]))
    ring_next = np.empty(len(order), dtype=np.int64)
    ring_next[order] = np.roll(order, -1)
    if len(order) < 3:
        return ring_next, 0.0
    a = centred
    e = a[ring_next] - a
    length = np.linalg.norm(e, axis=1)
    # signed distance of the centroid (the origin) from each edge's line, positive inside
    inside = (e[:, 0] * -a[:, 1] - e[:, 1] * -a[:, 0]) / np.maximum(length, 1e-12)
    return ring_next, float(max(inside.min(), 0.0))

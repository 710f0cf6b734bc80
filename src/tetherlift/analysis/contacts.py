"""Clearances of the whole tethered system to the cylinders, and its contact episodes.

The cylinders are vertical and unbounded in height, so every clearance is measured in the xy
plane (m, negative when intersecting):

* ``uav_obstacle`` (K, n, m): UAV body (a disc of ``body_radius``) to cylinder surface;
* ``cable_obstacle`` (K, n, m): cable i, the segment from UAV i to its anchor on the
  payload (a slack cable hangs in the vertical plane through its ends, so its xy trace is
  the same segment), to cylinder surface;
* ``payload_obstacle`` (K, m): the payload to cylinder surface: a point mass's point, a
  rigid box's xy outline (its edges' shadow; negative with the cylinder's axis inside it);
* ``uav_uav`` (K, P): the gap between two UAV bodies, for the P pairs that come within
  touching or are the closest of some sample (``uav_uav_pairs`` (P, 2), from 0; see
  :func:`~tetherlift.analysis.geometry.near_pairs`): every contact and every sample's least
  gap, in memory linear in the team (a 200-UAV team has 19,900 pairs).

An episode is a contact of one pair (a body and a cylinder, or two bodies) from the sample
it starts to the sample it ends; :func:`contact_episodes` counts them per kind, and
:func:`contact_events` says where each contact is, sample by sample, for the log and figures.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.spatial.transform import Rotation

from tetherlift.analysis.geometry import inside_hulls, near_pairs
from tetherlift.runlog import RunLog
from tetherlift.scenarios.config import Scenario
from tetherlift.sim.obstacles import cable_gaps, closest_point_2d, payload_gaps
from tetherlift.sim.params import box_corners

KINDS = ("uav_obstacle", "uav_uav", "cable_obstacle", "payload_obstacle")


def payload_corners(log: RunLog, scenario: Scenario) -> np.ndarray:
    """A rigid payload's 8 corners over time (K, 8, 3) m, world frame (corner c has the sign
    of bit 2, 1, 0 of c on x, y, z); the payload's point (K, 1, 3) for a point mass."""
    if scenario.payload.model != "rigid":
        return log.payload_pos[:, None, :]
    rotation = _payload_rotation(log)
    corners = box_corners(np.asarray(scenario.payload.size, dtype=float))
    return log.payload_pos[:, None, :] + np.einsum("kab,cb->kca", rotation, corners)


def _payload_rotation(log: RunLog) -> np.ndarray:
    """(K, 3, 3) the payload's body-to-world rotation at each sample."""
    return Rotation.from_quat(log.payload_quat, scalar_first=True).as_matrix()


def payload_clearance(log: RunLog, scenario: Scenario, radius: np.ndarray) -> np.ndarray:
    """(K, m) m: the payload to each cylinder's surface in xy (see the module docstring), by
    the simulator's own geometry (:func:`tetherlift.sim.obstacles.payload_gaps`)."""
    rigid = scenario.payload.model == "rigid"
    corners = box_corners(np.asarray(scenario.payload.size, dtype=float)) if rigid else None
    gaps = np.empty(log.obstacle_center.shape[:2])
    payload_gaps(
        np.ascontiguousarray(log.payload_pos),
        _payload_rotation(log) if rigid else np.zeros((len(gaps), 3, 3)),
        corners if rigid else np.zeros((0, 3)),
        np.ascontiguousarray(log.obstacle_center),
        gaps,
    )
    return gaps - radius


def cable_clearance(log: RunLog, radius: np.ndarray) -> np.ndarray:
    """(K, n, m) m: each cable's segment to each cylinder's surface in xy (a cut cable's
    inf: it hits nothing), by the simulator's own geometry
    (:func:`tetherlift.sim.obstacles.cable_gaps`)."""
    k, n, _ = log.uav_pos.shape
    gaps = np.empty((k, n, len(radius)))
    cable_gaps(
        np.ascontiguousarray(log.uav_pos),
        np.ascontiguousarray(log.cable_anchor),
        np.ascontiguousarray(log.obstacle_center),
        gaps,
    )
    return np.where(log.cable_cut[:, :, None], np.inf, gaps - radius)


def system_clearances(log: RunLog, scenario: Scenario) -> dict[str, np.ndarray]:
    """Every clearance of the module docstring, keyed by kind, and ``uav_uav_pairs``."""
    uav = log.uav_pos[:, :, None, :2]  # (K, n, 1, 2)
    centre = log.obstacle_center[:, None, :, :]  # (K, 1, m, 2)
    radius = np.array([o.radius for o in scenario.obstacles], dtype=float)
    body = scenario.airframe_array("body_radius")  # (n,) m
    separation, pairs = near_pairs(log.uav_pos, 2.0 * float(body.max()))
    return {
        "uav_uav_pairs": pairs,
        "uav_obstacle": np.linalg.norm(uav - centre, axis=-1) - radius - body[:, None],
        "uav_uav": separation - body[pairs[:, 0]] - body[pairs[:, 1]],
        "cable_obstacle": cable_clearance(log, radius),
        "payload_obstacle": payload_clearance(log, scenario, radius),
    }


def contacts_per_sample(clearances: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """(K,) int per kind: the pairs in contact (clearance below zero) at each sample."""
    return {
        kind: np.sum(clearances[kind].reshape(len(clearances[kind]), -1) < 0.0, axis=1)
        for kind in KINDS
    }


def _episodes(contact: np.ndarray) -> int:
    """How many times a column of a (K, ...) boolean array turns True (a True first sample
    counts)."""
    f = contact.reshape(contact.shape[0], -1)
    if f.shape[0] == 0:
        return 0
    return int(f[0].sum() + np.sum(f[1:] & ~f[:-1]))


def contact_episodes(clearances: dict[str, np.ndarray]) -> dict[str, int]:
    """Contact episodes (clearance below zero) of each kind."""
    return {kind: _episodes(clearances[kind] < 0.0) for kind in KINDS}


def obstacle_in_polygon(log: RunLog) -> np.ndarray:
    """(K,) bool: some cylinder's centre lies inside the UAVs' xy convex polygon."""
    m = log.obstacle_center.shape[1]
    inside = np.zeros(len(log.time), dtype=bool)
    for k in range(m):
        inside |= inside_hulls(log.uav_pos[:, :, :2], log.obstacle_center[:, k])
    return inside


class ContactEvent(NamedTuple):
    """One pair in contact at one logged sample: its ``kind`` (one of :data:`KINDS`), the
    ``sample`` index, ``first`` (the episode starts here) and where, ``xy`` (m, world): the
    UAV, the cable's point nearest the cylinder axis, the payload, or the middle of two UAVs."""

    kind: str
    sample: int
    first: bool
    xy: tuple[float, float]


def contact_events(log: RunLog, scenario: Scenario) -> list[ContactEvent]:
    """Every contact of every kind at every logged sample, in kind then sample order."""
    clearances = system_clearances(log, scenario)
    uav = log.uav_pos[:, :, :2]
    payload = log.payload_pos[:, :2]
    pairs = clearances["uav_uav_pairs"]
    events = []
    for kind in KINDS:
        contact = clearances[kind] < 0.0
        started = contact.copy()
        started[1:] &= ~contact[:-1]
        for index in zip(*np.nonzero(contact), strict=True):
            k = index[0]
            if kind == "uav_obstacle":
                xy = uav[k, index[1]]
            elif kind == "cable_obstacle":
                i, j = index[1], index[2]
                anchor = log.cable_anchor[k, i, :2]
                xy = np.array(closest_point_2d(*uav[k, i], *anchor, *log.obstacle_center[k, j]))
            elif kind == "payload_obstacle":
                xy = payload[k]
            else:
                i, j = pairs[index[1]]
                xy = 0.5 * (uav[k, i] + uav[k, j])
            events.append(
                ContactEvent(kind, int(k), bool(started[index]), (float(xy[0]), float(xy[1])))
            )
    return events

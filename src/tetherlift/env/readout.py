"""What an environment step reads back, in one compiled call on bound arrays.

Computing the observation vector and the reward's terms with numpy costs more than the ten
control steps of an environment step; :func:`readout` does it in one pass over the loop's own
buffers, bound once (:func:`tetherlift.binding.bind`), so a call costs about a microsecond.
"""

from __future__ import annotations

import math

from numba import njit

from tetherlift.jit import kernel

DISTANCE, SPREAD, CONTACTS, SPEED = 0, 1, 2, 3  # the entries of the terms array


@kernel
def read_env(obs, est, st, body_radius, vector, terms):
    """Fill ``vector`` (the observation of :mod:`tetherlift.env.transport`) and ``terms``:
    the centroid's distance to the target (m), the estimated tension spread, the contacts
    of the tethered system (truth) and the centroid's speed (m/s)."""
    n = obs.uav_pos.shape[0]
    m = obs.obstacle_center.shape[0]
    cx = cy = cz = vx = vy = vz = 0.0
    k = 0
    for i in range(n):
        cx += obs.uav_pos[i, 0] / n
        cy += obs.uav_pos[i, 1] / n
        cz += obs.uav_pos[i, 2] / n
        vx += obs.uav_vel[i, 0] / n
        vy += obs.uav_vel[i, 1] / n
        vz += obs.uav_vel[i, 2] / n
        for a in range(3):
            vector[k] = obs.uav_pos[i, a] - obs.target[a]
            vector[3 * n + k] = obs.uav_vel[i, a]
            vector[6 * n + k] = est.tension[i, a]
            k += 1
    base = 9 * n
    for j in range(m):
        vector[base + 2 * j] = obs.obstacle_center[j, 0] - cx
        vector[base + 2 * j + 1] = obs.obstacle_center[j, 1] - cy
        vector[base + 2 * m + 2 * j] = obs.obstacle_velocity[j, 0]
        vector[base + 2 * m + 2 * j + 1] = obs.obstacle_velocity[j, 1]
        vector[base + 4 * m + j] = obs.obstacle_radius[j]
    dx, dy, dz = cx - obs.target[0], cy - obs.target[1], cz - obs.target[2]
    terms[DISTANCE] = math.sqrt(dx * dx + dy * dy + dz * dz)
    terms[SPEED] = math.sqrt(vx * vx + vy * vy + vz * vz)
    low, high, mean = math.inf, 0.0, 0.0
    for i in range(n):
        t = est.tension[i]
        gamma = math.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2])
        low, high, mean = min(low, gamma), max(high, gamma), mean + gamma / n
    terms[SPREAD] = (high - low) / max(mean, 1e-12)
    contacts = 0
    for i in range(n):
        for j in range(m):
            contacts += st.uav_clearance[i, j] < 0.0
            contacts += st.cable_hits[i, j]
        for j in range(i + 1, n):
            d2 = 0.0
            for a in range(3):
                d = st.uav_pos[i, a] - st.uav_pos[j, a]
                d2 += d * d
            contacts += d2 < (body_radius[i] + body_radius[j]) ** 2
    for j in range(m):
        contacts += st.payload_hits[j]
    terms[CONTACTS] = contacts


@njit(cache=True)
def readout(bound) -> None:
    """:func:`read_env` on arguments bound by :func:`tetherlift.binding.bind`."""
    a = bound.args
    read_env(a[0], a[1], a[2], a[3], a[4], a[5])


@njit(cache=True)
def set_offset(action, offset, scale):
    """``offset`` (n, 3) m/s^2 = ``action`` clipped to [-1, 1] (NaN stays NaN) times ``scale``;
    one compiled call instead of numpy's clip, reshape and multiply (6 us of a 90 us step)."""
    flat = action.reshape(offset.shape)
    for i in range(offset.shape[0]):
        for c in range(offset.shape[1]):
            v = flat[i, c]
            offset[i, c] = (v if math.isnan(v) else min(1.0, max(-1.0, v))) * scale

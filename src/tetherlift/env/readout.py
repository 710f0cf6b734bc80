"""What an environment step reads back and scores, in compiled calls on bound arrays.

Computing the observation vector and the reward's terms with numpy costs more than the ten
control steps of an environment step; :func:`readout` does it in one pass over the loop's own
buffers, bound once (:func:`tetherlift.binding.bind`), so a call costs about a microsecond.
:func:`score` turns the terms into rewards and episode ends for every row of an
:class:`EpisodeRows` (one per environment: one for the single environment, B for the vector
one), so both score with the same code.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numba import njit

from tetherlift.jit import kernel
from tetherlift.measures import crew_centroid_kernel, crew_spread_kernel

# the entries of a terms row
DISTANCE, SPREAD, CONTACTS, SPEED, STEP, TIME = 0, 1, 2, 3, 4, 5
TERMS = 6


class EpisodeRows(NamedTuple):
    """What each environment of a batch reads and scores, one row per environment."""

    observation: np.ndarray  # (B, size) float64, the observation vectors
    terms: np.ndarray  # (B, TERMS): distance m, spread, contacts, speed m/s, step, time s
    previous: np.ndarray  # (B,) m, the centroid's distance to the target a step before
    cruise_step: np.ndarray  # (B,) m, the planner's cruise speed times the step
    end_step: np.ndarray  # (B,) int64, the control step the episode is truncated at
    tolerance: np.ndarray  # (B,) m, the scenario's target tolerance
    settle: np.ndarray  # (B,) m/s, the scenario's settle speed
    max_offset: np.ndarray  # (B,) m/s^2, what an action of 1 asks
    goal_step: np.ndarray  # (B,) int64, the control step the environment step ends at
    status: np.ndarray  # (B,) int64, the loop's status after the step
    reward: np.ndarray  # (B,)
    progress: np.ndarray  # (B,), closer to the target by, in cruise steps
    terminated: np.ndarray  # (B,) bool
    truncated: np.ndarray  # (B,) bool


def make_rows(count: int, size: int) -> EpisodeRows:
    """:class:`EpisodeRows` for ``count`` environments of observations of ``size``."""
    shapes = {"observation": (count, size), "terms": (count, TERMS)}
    dtypes = {"end_step": np.int64, "goal_step": np.int64, "status": np.int64}
    dtypes |= {"terminated": np.bool_, "truncated": np.bool_}
    return EpisodeRows(
        **{
            name: np.zeros(shapes.get(name, count), dtype=dtypes.get(name, np.float64))
            for name in EpisodeRows._fields
        }
    )


class ReadArguments(NamedTuple):
    """What :func:`readout` reads and fills, bound once per episode (and again after the team
    re-formed)."""

    obs: Any  # the team's ObservationArrays
    est: Any  # the cables' tension estimates (EstimateArrays)
    truth: Any  # the simulator's StateArrays (contacts: a training signal, not an input)
    body_radius: np.ndarray  # (n,) m
    crew: np.ndarray  # (k,) int64, the UAVs still in the team
    scratch: np.ndarray  # (2, 3)
    vector: np.ndarray  # the observation vector this environment fills
    terms: np.ndarray  # (TERMS,) its terms row


@kernel
def read_env(obs, est, st, body_radius, crew, scratch, vector, terms):
    """Fill ``vector`` (the observation of :mod:`tetherlift.env.transport`, with as many
    cylinder slots as it has room for, those past the mission's cylinders zeros) and
    ``terms``:
    the crew's centroid's distance to the target (m), the crew's estimated tension spread,
    the contacts of the tethered system (truth, every UAV's), the crew's centroid's speed
    (m/s), the step and the time (s). The crew: the UAVs ``crew`` (k,) still in the team
    (all of them until the team calls one lost), as the metrics count them
    (:mod:`tetherlift.measures`); ``scratch`` (2, 3) room for its centroid and velocity."""
    n = obs.uav_pos.shape[0]
    m = obs.obstacle_center.shape[0]
    k = 0
    for i in range(n):
        for a in range(3):
            vector[k] = obs.uav_pos[i, a] - obs.target[a]
            vector[3 * n + k] = obs.uav_vel[i, a]
            vector[6 * n + k] = est.tension[i, a]
            k += 1
    centroid, velocity = scratch[0], scratch[1]
    crew_centroid_kernel(obs.uav_pos, crew, centroid)
    crew_centroid_kernel(obs.uav_vel, crew, velocity)
    cx, cy, cz = centroid[0], centroid[1], centroid[2]
    vx, vy, vz = velocity[0], velocity[1], velocity[2]
    base = 9 * n
    slots = (vector.shape[0] - base) // 5  # m or more: the slots past m are zeros
    for j in range(slots):
        seen = j < m
        vector[base + 2 * j] = obs.obstacle_center[j, 0] - cx if seen else 0.0
        vector[base + 2 * j + 1] = obs.obstacle_center[j, 1] - cy if seen else 0.0
        vector[base + 2 * slots + 2 * j] = obs.obstacle_velocity[j, 0] if seen else 0.0
        vector[base + 2 * slots + 2 * j + 1] = obs.obstacle_velocity[j, 1] if seen else 0.0
        vector[base + 4 * slots + j] = obs.obstacle_radius[j] if seen else 0.0
    dx, dy, dz = cx - obs.target[0], cy - obs.target[1], cz - obs.target[2]
    terms[DISTANCE] = math.sqrt(dx * dx + dy * dy + dz * dz)
    terms[SPEED] = math.sqrt(vx * vx + vy * vy + vz * vz)
    terms[SPREAD] = crew_spread_kernel(est.tension, crew)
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
    terms[STEP] = st.step[0]
    terms[TIME] = st.time[0]


@njit(cache=True)
def readout(bound) -> None:
    """:func:`read_env` on arguments bound by :func:`tetherlift.binding.bind`."""
    a = bound.args
    read_env(a.obs, a.est, a.truth, a.body_radius, a.crew, a.scratch, a.vector, a.terms)


@njit(cache=True)
def readout_all(bounds) -> None:
    """:func:`readout` on each of ``bounds`` (a numba typed List)."""
    for k in range(len(bounds)):
        readout(bounds[k])


@njit(cache=True)
def score(bound, spread_weight, contact_penalty) -> None:
    """Every row's reward and episode end (``bound``: an :class:`EpisodeRows`, bound), from
    its terms and status (see :mod:`tetherlift.env.transport`): a status other than 0
    (diverged) terminates with reward ``-contact_penalty``; else the progress in cruise steps
    less the weighted spread and contacts, terminated when the centroid settled within the
    tolerance, truncated at the end step."""
    rows = bound.args
    for k in range(rows.reward.shape[0]):
        t = rows.terms[k]
        if rows.status[k] != 0:
            rows.reward[k] = -contact_penalty
            rows.progress[k] = 0.0
            rows.terminated[k] = True
            rows.truncated[k] = False
            continue
        progress = (rows.previous[k] - t[DISTANCE]) / rows.cruise_step[k]
        rows.previous[k] = t[DISTANCE]
        rows.progress[k] = progress
        rows.reward[k] = progress - spread_weight * t[SPREAD] - contact_penalty * t[CONTACTS]
        reached = t[DISTANCE] <= rows.tolerance[k] and t[SPEED] <= rows.settle[k]
        rows.terminated[k] = reached
        rows.truncated[k] = t[STEP] >= rows.end_step[k] and not reached


@njit(cache=True)
def apply_actions(bound, offsets, actions, first, control_steps, skip, n_steps) -> None:
    """Row ``first + j``'s correction from ``actions[j]`` (each (n, 3), into ``offsets[j]``,
    a numba typed List of the planners' offsets), its goal step ``control_steps`` on (the
    episode's end at most) and ``n_steps[j]`` to run there; none where ``skip[j]``
    (``bound``: an :class:`EpisodeRows`, bound)."""
    rows = bound.args
    for j in range(len(offsets)):
        if skip[j]:
            n_steps[j] = 0
            continue
        k = first + j
        set_offset(actions[j], offsets[j], rows.max_offset[k])
        now = int(rows.terms[k, STEP])
        rows.goal_step[k] = min(now + control_steps, rows.end_step[k])
        n_steps[j] = rows.goal_step[k] - now


@njit(cache=True)
def set_offset(action, offset, scale):
    """``offset`` (n, 3) m/s^2 = ``action`` clipped to [-1, 1] (NaN stays NaN) times ``scale``;
    one compiled call instead of numpy's clip, reshape and multiply (6 us of a 90 us step)."""
    flat = action.reshape(offset.shape)
    for i in range(offset.shape[0]):
        for c in range(offset.shape[1]):
            v = flat[i, c]
            offset[i, c] = (v if math.isnan(v) else min(1.0, max(-1.0, v))) * scale

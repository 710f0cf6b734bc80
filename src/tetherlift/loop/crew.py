"""The UAVs a planner flies after the team has lost some: their rows of the signals.

A team that calls a UAV lost (:mod:`tetherlift.estimation.loss_monitor`) flies on as a team
of the others: the host builds a planner for them, and each step the loop gathers their rows
of the observation and the estimates into buffers of that size, runs the planner on them and
scatters its reference back (the lost UAVs keep the reference the host gave them).
"""

from typing import NamedTuple

import numpy as np

from tetherlift.contracts import EstimateArrays, ObservationArrays, ReferenceArrays
from tetherlift.jit import kernel


class Crew(NamedTuple):
    """The UAVs the planner flies and their rows of the signals (sized by the crew)."""

    active: np.ndarray  # (k,) int64, which of the loop's UAVs (from 0), in order
    obs: ObservationArrays  # their rows of the observation (gathered each step)
    est: EstimateArrays  # their rows of the cables' tension estimates (gathered)
    ref: ReferenceArrays  # the planner's reference for them (scattered back)


@kernel
def gather_crew(active, obs, est, crew_obs, crew_est):
    """The rows ``active`` (k,) of ``obs`` and ``est`` into the crew's buffers; the
    obstacles, the target and the time as they are."""
    crew_obs.time[0] = obs.time[0]
    for r in range(active.shape[0]):
        i = active[r]
        for c in range(3):
            crew_obs.uav_pos[r, c] = obs.uav_pos[i, c]
            crew_obs.uav_vel[r, c] = obs.uav_vel[i, c]
            crew_obs.euler[r, c] = obs.euler[i, c]
            crew_obs.euler_rate[r, c] = obs.euler_rate[i, c]
            crew_obs.body_rate[r, c] = obs.body_rate[i, c]
            crew_obs.torque_cmd[r, c] = obs.torque_cmd[i, c]
            crew_est.tension[r, c] = est.tension[i, c]
            crew_est.tension_rate[r, c] = est.tension_rate[i, c]
        crew_obs.thrust_cmd[r] = obs.thrust_cmd[i]
    for k in range(obs.obstacle_center.shape[0]):
        for c in range(2):
            crew_obs.obstacle_center[k, c] = obs.obstacle_center[k, c]
            crew_obs.obstacle_velocity[k, c] = obs.obstacle_velocity[k, c]
        crew_obs.obstacle_radius[k] = obs.obstacle_radius[k]
    for c in range(3):
        crew_obs.target[c] = obs.target[c]


@kernel
def scatter_crew(active, crew_ref, ref):
    """The crew's reference into the rows ``active`` of ``ref``."""
    for r in range(active.shape[0]):
        i = active[r]
        for c in range(3):
            ref.pos[i, c] = crew_ref.pos[r, c]
            ref.vel[i, c] = crew_ref.vel[r, c]
            ref.acc[i, c] = crew_ref.acc[r, c]
            ref.jerk[i, c] = crew_ref.jerk[r, c]
        ref.yaw[i] = crew_ref.yaw[r]

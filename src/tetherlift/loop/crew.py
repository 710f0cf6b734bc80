"""The UAVs a planner flies after the team has lost some: their rows of the signals.

A team that calls a UAV lost (:mod:`tetherlift.estimation.loss_monitor`) flies on as a team
of the others: the host builds a planner for them, and each step the loop gathers their rows
of the observation and the estimates into buffers of that size, runs the planner on them and
scatters its reference back. The lost UAVs are sent clear (:class:`Clearance`): each flies a
straight line to the point the host gave it at a bounded speed (a reference that jumped there
would fly it at whatever speed its controller reaches: 6.8 m/s up a 16 m climb on a
14-UAV team, beyond the 5 m/s a MAVLink flight allows). The crew's planner does not see it:
it must leave the crew's way fast (at 1 m/s a UAV of the crew flew into it on that climb).
"""

import math
from typing import NamedTuple

import numpy as np

from tetherlift.contracts import EstimateArrays, ObservationArrays, ReferenceArrays
from tetherlift.jit import kernel


class Clearance(NamedTuple):
    """The UAVs sent clear of the team and where to (every UAV's row, the loop's size)."""

    going: np.ndarray  # (n,) bool, sent clear
    point_m: np.ndarray  # (n, 3) m, world frame: where each flies to, then holds
    speed_m_s: float  # how fast each flies there
    step_s: float  # s, the control step
    tied_n: np.ndarray  # (n,) N, a cable tension estimate this high says the cable is tied


def make_clearance(n: int, speed_m_s: float, step_s: float, tied_n: np.ndarray) -> Clearance:
    """No UAV sent clear yet, for n UAVs flown at ``step_s`` (s); ``tied_n`` (n,) N."""
    tied = np.asarray(tied_n, dtype=float)
    return Clearance(np.zeros(n, dtype=np.bool_), np.zeros((n, 3)), float(speed_m_s), step_s, tied)


class Descent(NamedTuple):
    """The team's target while it sets the payload down: it first glides on with the crew's
    velocity, braking (the crew stops without setting the payload swinging), then comes
    down."""

    going: np.ndarray  # (1,) bool, setting down
    height_m: np.ndarray  # (1,) m, world z: the target's height it stops at
    glide_m_s: np.ndarray  # (2,) m/s, world frame: the target's horizontal velocity now
    brake_m_s2: np.ndarray  # (1,) m/s^2, how fast that velocity comes down to 0
    speed_m_s: float  # how fast the target comes down
    step_s: float  # s, the control step


def make_descent(speed_m_s: float, step_s: float) -> Descent:
    """Not setting down, the target to come down at ``speed_m_s`` once it does."""
    f = np.zeros
    return Descent(f(1, dtype=np.bool_), f(1), f(2), f(1), float(speed_m_s), float(step_s))


def brake_for(speed_m_s: float, depth_m: float, gravity_m_s2: float) -> float:
    """m/s^2, the braking that leaves a payload hanging ``depth_m`` below the team swinging
    at no more than ``speed_m_s``: a pendulum of that length braked at a swings at about a
    over its angular frequency sqrt(g / depth) (no depth estimate, 0: a millimetre deep,
    braking hard)."""
    return speed_m_s * math.sqrt(gravity_m_s2 / max(depth_m, 1e-3))


@kernel
def lower_target(descent, target):
    """While setting down, ``target`` (3,) m one control step on: while it glides, along
    ``glide_m_s``, which comes down by ``brake_m_s2`` a second (its height held: the
    payload is not set down while it moves); then one step lower at ``speed_m_s``, down to
    ``height_m``. The planner follows a target that moves that gently, whatever its
    cruise, and the payload meets the floor that slowly."""
    if not descent.going[0]:
        return
    dt = descent.step_s
    glide = math.hypot(descent.glide_m_s[0], descent.glide_m_s[1])
    if glide > 0.0:
        kept = max(0.0, glide - descent.brake_m_s2[0] * dt) / glide
        for c in range(2):
            target[c] += descent.glide_m_s[c] * dt
            descent.glide_m_s[c] *= kept
        return
    target[2] = max(descent.height_m[0], target[2] - descent.speed_m_s * dt)


class Crew(NamedTuple):
    """The UAVs the planner flies and their rows of the signals (sized by the crew), and
    the ones sent clear."""

    active: np.ndarray  # (k,) int64, which of the loop's UAVs (from 0), in order
    obs: ObservationArrays  # their rows of the observation (gathered each step)
    est: EstimateArrays  # their rows of the cables' tension estimates (gathered)
    ref: ReferenceArrays  # the planner's reference for them (scattered back)
    clearance: Clearance  # the lost UAVs' way clear
    descent: Descent  # the target's way down while the team sets the payload down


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


@kernel
def steer_clear(clearance, ref, cable):
    """Each UAV sent clear one control step along the straight line from its reference to
    its point, at ``speed_m_s``: the reference's position that much further (never past the
    point), its velocity along the line (0 once there), its acceleration and jerk 0.

    A UAV whose cable tension estimate (``cable``, the cables' EstimateArrays) reaches its
    ``tied_n`` on the way is still tied to the payload (its call was wrong, or the cable
    caught): it stops where its reference is and holds there, rather than lift its side of
    the payload."""
    step_m = clearance.speed_m_s * clearance.step_s
    for i in range(clearance.going.shape[0]):
        if not clearance.going[i]:
            continue
        t = cable.tension[i]
        if t[0] * t[0] + t[1] * t[1] + t[2] * t[2] >= clearance.tied_n[i] ** 2:
            for c in range(3):
                clearance.point_m[i, c] = ref.pos[i, c]
        left_m = 0.0
        for c in range(3):
            left_m += (clearance.point_m[i, c] - ref.pos[i, c]) ** 2
        left_m = math.sqrt(left_m)
        there = left_m <= step_m
        for c in range(3):
            along = 0.0 if there else (clearance.point_m[i, c] - ref.pos[i, c]) / left_m
            ref.pos[i, c] = clearance.point_m[i, c] if there else ref.pos[i, c] + along * step_m
            ref.vel[i, c] = along * clearance.speed_m_s
            ref.acc[i, c] = 0.0
            ref.jerk[i, c] = 0.0

"""Telling the cables' pull from the air's push, from what the team has.

The tension observer (15) of each UAV estimates every force on it that its thrust and weight
do not explain: the cable's pull, and in wind the air's drag too. Read as "tension", drag
makes the planner balance tension plus drag (the true tensions drift apart in a crosswind).
:func:`separate_air` splits the two with what the team knows, under three assumptions:

* **The air is common to the team**: the UAVs fly in the same wind at the same speed, so the
  drag on each is its share of the team's total, in proportion to its airframe's mass
  (alike airframes; an airframe's drag area scales with its size).
* **The payload settles**: it moves with the team, so its acceleration is the team's
  reference acceleration ``a`` (the mean over the UAVs still in the team). Its mass then
  follows from the vertical: the cables hold its weight, ``m^ = sum_i T^_iz / (g + a_z)``.
* **The payload's own drag is the air's**: the horizontal pull of the cables sums to
  ``m a_h`` (the payload's drag, which is truly carried by the cables, is counted as the
  air's; a payload of drag ``c_p`` biases each of n equal UAVs' estimate by about
  ``c_p |w| / n``).

Then the air's total horizontal push on the team is ``A = m^ a_h - sum_i T^_ih`` (the
observer reads ``T^_i = T_i - D_i``), low-passed over ``filter_s`` (the payload's swing
averages out; the mean wind and its slow changes pass), and UAV i's cable pulls
``T^_i + share_i A``. The vertical stays as the observer has it: vertical drag cannot be told
from the payload's weight. Geometry alone cannot do better: when the cables' tensions per
unit length are equal (a balanced team), a push common to all UAVs looks exactly like the
payload hanging elsewhere, so the lines along the estimates still meet at a point.

The controllers keep the observer's full estimate (they must cancel drag as well as the
cable); the planner, the log and the learning environments read the separated one. It reads
no truth: the boundary holds (``tests/control/test_boundary.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from tetherlift.contracts import BoxArrays, EstimateArrays
from tetherlift.errors import ConfigError
from tetherlift.jit import inline_kernel
from tetherlift.vehicles import GRAVITY_M_S2, UavTeam


class AirParams(NamedTuple):
    """Fixed parameters of the separation."""

    enabled: bool
    gravity: float  # m/s^2
    mass: np.ndarray  # (n,) kg, each airframe's mass (its share of the air's push)
    smoothing: float  # dt / filter_s, the low-pass filter's gain per step


class AirState(NamedTuple):
    """What the separation remembers between steps."""

    member: np.ndarray  # (n,) bool, the UAV is still in the team (not called lost)
    started: np.ndarray  # (1,) bool
    air_force: np.ndarray  # (3,) N, the air's filtered horizontal push on the whole team
    carried_mass_est: np.ndarray  # (1,) kg, m^ of the last step: the mass the team holds up


@dataclass(frozen=True)
class AirSeparation:
    """The team's separation of the air's push from the cables' pull (see the module
    docstring). ``filter_s``: s, the time constant of the air's estimate (default 10 s, longer
    than the swing of a payload on cables up to 25 m, whose period is 10 s: a swinging
    payload's pull is not the air's, and it averages out; the mean wind passes)."""

    enabled: bool = True
    filter_s: float = 10.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.filter_s) and self.filter_s > 0.0):
            raise ConfigError(f"air_separation.filter_s: must be > 0 s, got {self.filter_s}")

    def build(self, team: UavTeam, dt: float) -> BoxArrays:
        """Parameters and state for the team ``team`` flown at ``dt`` s."""
        params = AirParams(
            enabled=bool(self.enabled),
            gravity=GRAVITY_M_S2,
            mass=team.mass.copy(),
            smoothing=min(1.0, float(dt) / self.filter_s),
        )
        state = AirState(
            member=np.ones(team.n, dtype=np.bool_),
            started=np.zeros(1, dtype=np.bool_),
            air_force=np.zeros(3),
            carried_mass_est=np.zeros(1),
        )
        return BoxArrays(params, state)


@inline_kernel
def separate_air(ap, state, signals):
    """The air separation's box of the loop (``signals`` an
    :class:`~tetherlift.contracts.AirSignals`): write the cables' tensions ``signals.cable``
    from the controller's estimates ``signals.est`` (cable plus air) and the reference
    ``signals.ref`` of the step. UAVs no longer in the team keep their estimates as they are
    and take no share. Disabled, it does nothing (the planner reads the controller's
    estimates). Returns 0 (LoopStatus.OK)."""
    if not ap.enabled:
        return 0
    ref, est, cable = signals.ref, signals.est, signals.cable
    n = est.tension.shape[0]
    members = 0
    mass_total = 0.0
    vertical = 0.0
    pull_x = pull_y = 0.0
    acc_x = acc_y = acc_z = 0.0
    for i in range(n):
        if state.member[i]:
            members += 1
            mass_total += ap.mass[i]
            vertical += est.tension[i, 2]
            pull_x += est.tension[i, 0]
            pull_y += est.tension[i, 1]
            acc_x += ref.acc[i, 0]
            acc_y += ref.acc[i, 1]
            acc_z += ref.acc[i, 2]
    if members > 0:
        acc_x /= members
        acc_y /= members
        acc_z /= members
        lift = max(ap.gravity + acc_z, 0.1 * ap.gravity)
        carried = max(vertical, 0.0) / lift
        state.carried_mass_est[0] = carried
        raw_x = carried * acc_x - pull_x
        raw_y = carried * acc_y - pull_y
        if state.started[0]:
            state.air_force[0] += ap.smoothing * (raw_x - state.air_force[0])
            state.air_force[1] += ap.smoothing * (raw_y - state.air_force[1])
        else:
            state.air_force[0] = raw_x
            state.air_force[1] = raw_y
            state.started[0] = True
    for i in range(n):
        share = ap.mass[i] / mass_total if state.member[i] and mass_total > 0.0 else 0.0
        for c in range(3):
            air = share * state.air_force[c] if c < 2 else 0.0
            cable.tension[i, c] = est.tension[i, c] + air
            cable.tension_rate[i, c] = est.tension_rate[i, c]
    return 0


def cable_buffers(est: EstimateArrays, ap: AirParams) -> EstimateArrays:
    """Where the separated estimates go: new buffers, or the controller's own when the
    separation is off (the planner then reads the controller's estimates as they are)."""
    if not ap.enabled:
        return est
    return EstimateArrays(np.zeros_like(est.tension), np.zeros_like(est.tension_rate))

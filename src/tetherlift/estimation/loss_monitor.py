"""Noticing a lost vehicle from what the team has: its estimated tensions and its tracking.

Three ways a UAV is lost to the transport, each noticed by :func:`watch_losses` (one
compiled call per look while the planner is in charge) from the team's own signals:

* ``CABLE``: its cable no longer holds it to the payload (released, or snapped). A slack
  spell starts when its estimated tension drops from half the team's median or more to
  below ``slack_share`` of it within ``drop_s``, while that median is above ``carry_floor``
  of the lightest UAV's weight (a cable of a statically indeterminate team that the sharing
  has let go slack fades out instead of dropping; a hover with no load is not a loss). A
  slack cable is not a released one: a team of more than three UAVs holds a point payload
  with cables slack for good. So the monitor confirms it by geometry. Each look it finds
  where the lines along the carrying cables' estimates meet (the least-squares point of
  :func:`~tetherlift.plan.footprint.estimate_payload`, where the payload hangs), and each
  carrying cable's *reach*, its UAV's distance from that point, low-passed over
  ``reach_filter_s`` (a taut cable's length, to the point where the lines meet). A tied
  cable can be slack only within its reach; a UAV slack ``confirm_s`` after the drop and
  farther than its reach by ``reach_share`` of it (or four times the spread of that
  distance while it carried, if more) has no cable. Where the geometry cannot judge (the
  carrying cables' lines near parallel, fewer than two with a reach, or their distances off
  their reaches: a swing, a plate turning), a drop slack for ``cable_window_s`` is called
  if no look in that window placed the UAV within its reach (a transient's slack spell
  lasts far less);
* ``NOT_FOLLOWING``: it no longer follows its commands (rotors lost, a motor failing): it
  asks for all the thrust it has and still its estimated position stays off its reference by
  more than ``follow_error_m`` and more than ``follow_ratio`` times the team's median error,
  for ``follow_window_s`` (a UAV squeezing past a cylinder may lag its reference; it does
  not do so at full thrust);
* ``THRUST_LOST``: its rotors no longer give the thrust it commands (stopped, or failing).
  Each look compares the force its own measured acceleration shows, ``m dv/dt``, with the
  force its command and its tension estimate predict (the tension observer's model,
  ``m v' = u R e3 + m g - T^``, :mod:`tetherlift.control.observer`), with the estimate of
  ``thrust_baseline_s`` before (the observer takes a lost thrust up as "tension" within
  some 30 ms, and would explain it away). The shortfall is the residual's part along the
  body z axis less its part across it (a cable caught taut at an angle pulls from aside as
  much as from below; a lost thrust is all along the axis), as a share, ``deficit`` (at
  most 1), of the thrust that holds the UAV itself up (``u - T^ . R e3``: a UAV in free
  fall, its rotors stopped and its cable slack, is short of all of it) or of its weight if
  that is more (a UAV descending on little thrust is short of a share of its weight, not
  of all its thrust, when its cable catches). A one-sided CUSUM per UAV,
  ``S = max(0, S + deficit - thrust_deficit)``, calls it lost at ``thrust_trip``: a UAV
  whose rotors stopped ``thrust_trip / (1 - thrust_deficit)`` looks after it (30 ms with
  the defaults), before it has fallen 5 mm, and only it. It sees a loss of most of that
  thrust at once (above ``thrust_deficit + thrust_trip / L``, L the looks in
  ``thrust_baseline_s``: 0.8 with the defaults); a smaller or a slower one is left to the
  rule above. A cable caught taut pulls the UAV down by its share of the load, which the
  controller answers with more thrust within milliseconds, and ``thrust_baseline_s`` later
  the estimate holds it.

No cable and no UAV not following is called lost in the first ``settle_s`` of the
planner's flight nor in the ``settle_s`` after the team re-formed; the counters run
meanwhile, and a cable released then is called when the quiet ends, if it is slack still
(and beyond its reach, where the geometry judges).
A lost thrust is called in the quiet too: it bears no transient's mark. A cable that has
not carried since the start is no drop: a formation of more than three UAVs starts with
slack cables, statically indeterminate until the tension sharing has spread the load. A
released cable is noticed ``confirm_s`` (1 s) after its tension estimate falls, or as soon after
as its UAV is beyond its reach (``cable_window_s``, 5 s, where the geometry cannot judge); a
UAV that stopped following, ``follow_window_s`` (0.5 s) after it is that far off.

It looks every CHECK_S, against the team's medians (the median, not the mean: a UAV whose
rotors stopped reads a huge "tension", which would make every other cable look slack).

The velocities are the team's own (the state estimator's with the lab sensors, the
telemetry's over MAVLink), differenced over the look; a look with no newer measurement
(``obs.time`` unchanged) is skipped.

A UAV noticed lost stays lost. The host (:class:`~tetherlift.loop.ClosedLoop`) then flies
the others on as a team of their own (a planner built for them), and sends the lost UAV
clear: it climbs at ``clear_speed_m_s`` to ``clear_climb_m`` above the team's highest UAV
(now, and as it will fly at the target) and holds there; if its cable's tension estimate
reaches ``tied_share`` of its weight on the way, its cable is still tied (a wrong call),
and it stops where it is rather than lift its side of the payload. A UAV that stopped
following its commands, or lost its thrust (:data:`STOPPED_FLYING`), is doubt about the
whole team (a UAV whose rotors stopped hangs from the payload on its cable, and the others
now carry it too): with ``set_down`` and a floor the team knows, the others do not fly on
to the target but set the payload down below them
(:meth:`~tetherlift.loop.ClosedLoop.set_down_target`), their target coming down at
``set_down_speed_m_s``. It reads no truth: the boundary holds (``tests/control/test_boundary.py``).

"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum
from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from tetherlift.contracts import STATUS_UAV_LOST, BoxArrays, LossReport, make_loss_report
from tetherlift.errors import ConfigError
from tetherlift.jit import inline_kernel, kernel
from tetherlift.plan.footprint import estimate_payload
from tetherlift.rotations import thrust_direction_from_euler
from tetherlift.vehicles import GRAVITY_M_S2, UavTeam

CHECK_S = 0.01  # s between two looks of the monitor (a median of the team each look)
NEVER = -(2**62)  # the look a cable that never carried last carried at
CARRY_SHARE = 0.5  # of the team's median tension: a cable this loaded carries
SATURATED_SHARE = 0.99  # of the thrust limit: a command above asks for all there is
# the carrying cables' lines meet at a point the monitor trusts if they spread this much
# (1 - the largest eigenvalue of their mean d d^T: a ring of cables 8 degrees off vertical)
LINES_SPREAD_MIN = 0.02


class LossCause(IntEnum):
    """Why a UAV was dropped from the team (kernels store the integer)."""

    NONE = 0
    CABLE = 1  # its cable stopped carrying while the others carried
    NOT_FOLLOWING = 2  # it stopped following its commands
    THRUST_LOST = 3  # its rotors stopped giving the thrust it commands


# the causes that leave a UAV hanging on its cable, no longer flying: the team sets down
STOPPED_FLYING = (LossCause.NOT_FOLLOWING, LossCause.THRUST_LOST)


def loss_call(uav: int, cause: int, at_s: float) -> dict:
    """One loss call as ``metrics.json`` lists it (``uavs_lost``): the UAV's number (from 1;
    ``uav`` counts from 0), when it was called (s) and why (``cable``: its cable stopped
    carrying; ``not_following``: it stopped following its commands; ``thrust_lost``: its
    rotors stopped giving the thrust it commands)."""
    return {
        "uav": int(uav) + 1,
        "detected_at_s": float(at_s),
        "cause": LossCause(cause).name.lower(),
    }


# the causes as plain integers for the kernels
CAUSE_NONE = int(LossCause.NONE)
CAUSE_CABLE = int(LossCause.CABLE)
CAUSE_NOT_FOLLOWING = int(LossCause.NOT_FOLLOWING)
CAUSE_THRUST_LOST = int(LossCause.THRUST_LOST)


@dataclass(frozen=True)
class LossMonitor:
    """When the team calls one of its UAVs lost (team side; see the module docstring).

    ``follow_error_m`` ``None``: a third of the smallest start spacing of two UAVs, at most
    1 m (a team of any scale: a UAV that far off its reference is in its neighbour's place).
    ``thrust_deficit`` (a share of the thrust that holds the UAV up) and ``thrust_trip``
    (that share times looks): the thrust-loss CUSUM's allowance and its threshold;
    ``thrust_baseline_s`` how old the tension estimate it predicts the force with is.
    ``confirm_s``: s a released cable stays slack before it is called, its UAV beyond its
    reach by ``reach_share`` of it; ``reach_filter_s``: s, the reach's low-pass;
    ``cable_window_s``: s slack before a call where the geometry cannot judge.
    """

    enabled: bool = True
    cable_window_s: float = 5.0
    confirm_s: float = 1.0
    reach_filter_s: float = 1.0
    reach_share: float = 0.02
    drop_s: float = 1.0
    slack_share: float = 0.1
    carry_floor: float = 0.02
    follow_error_m: float | None = None
    follow_window_s: float = 0.5
    follow_ratio: float = 5.0
    thrust_deficit: float = 0.5
    thrust_trip: float = 1.5
    thrust_baseline_s: float = 0.05
    clear_climb_m: float = 2.0
    # m/s: fast out of the crew's way (its planner does not see the lost UAV), below the
    # 5 m/s a MAVLink flight allows (tetherlift.mavlink.bridge.Safety) with the overshoot
    clear_speed_m_s: float = 4.0
    # of its own weight: a lost UAV whose cable estimate reaches this on its way clear is
    # still tied, and stops there (tetherlift.loop.crew.steer_clear)
    tied_share: float = 0.25
    settle_s: float = 5.0
    set_down: bool = True
    # m/s: the target comes down this fast while the team sets down, so that the payload
    # meets the floor at half the 0.5 m/s a safe touchdown allows
    # (tetherlift.analysis.metrics.TOUCHDOWN_SPEED_MAX_M_S), with its swing
    set_down_speed_m_s: float = 0.25

    def __post_init__(self) -> None:
        for name in (
            "drop_s",
            "cable_window_s",
            "confirm_s",
            "reach_filter_s",
            "follow_window_s",
            "clear_climb_m",
            "clear_speed_m_s",
            "set_down_speed_m_s",
            "follow_ratio",
            "settle_s",
            "thrust_trip",
            "thrust_baseline_s",
        ):
            if not float(getattr(self, name)) > 0.0:
                raise ConfigError(f"loss_monitor.{name}: must be > 0, got {getattr(self, name)}")
        for name in ("slack_share", "carry_floor", "thrust_deficit", "tied_share", "reach_share"):
            if not 0.0 < float(getattr(self, name)) < 1.0:
                raise ConfigError(
                    f"loss_monitor.{name}: must be in (0, 1), got {getattr(self, name)}"
                )
        if self.follow_error_m is not None and not float(self.follow_error_m) > 0.0:
            raise ConfigError(
                f"loss_monitor.follow_error_m: must be > 0, got {self.follow_error_m}"
            )

    def follow_error_for(self, start: np.ndarray) -> float:
        """m, the tracking error that counts as not following, for a team starting at
        ``start`` (n, 3) m."""
        if self.follow_error_m is not None:
            return float(self.follow_error_m)
        points = np.asarray(start, dtype=float)
        nearest = cKDTree(points).query(points, k=2)[0][:, 1]  # each UAV's nearest other
        return float(min(1.0, nearest.min() / 3.0))

    def settle(self, ms: MonitorState, dt: float) -> None:
        """Call no loss for ``settle_s`` (after the team re-formed: the others' transient is
        no loss); a drop during it is called when it ends, if its cable is still slack."""
        ms.off_checks[:] = 0
        ms.deficit_sum[:] = 0.0
        ms.quiet_until[0] = ms.steps[0] + round(self.settle_s / dt)

    def build(self, team: UavTeam, start: np.ndarray, dt: float):
        """Parameters and a fresh state for the team."""
        check = max(1, round(CHECK_S / dt))
        params = MonitorParams(
            enabled=bool(self.enabled),
            check_steps=check,
            cable_checks=max(1, round(self.cable_window_s / (check * dt))),
            confirm_checks=max(1, round(self.confirm_s / (check * dt))),
            reach_gain=min(1.0, check * dt / self.reach_filter_s),
            reach_share=float(self.reach_share),
            drop_checks=max(1, round(self.drop_s / (check * dt))),
            follow_checks=max(1, round(self.follow_window_s / (check * dt))),
            slack_share=float(self.slack_share),
            carry_floor_n=float(self.carry_floor * team.mass.min() * GRAVITY_M_S2),
            follow_error_m=self.follow_error_for(start),
            follow_ratio=float(self.follow_ratio),
            thrust_limit=SATURATED_SHARE * team.thrust_max,
            mass=team.mass.astype(float),
            thrust_min=team.thrust_min.astype(float),
            thrust_max=team.thrust_max.astype(float),
            thrust_deficit=float(self.thrust_deficit),
            thrust_trip=float(self.thrust_trip),
        )
        n = team.n
        state = MonitorState(
            steps=np.zeros(1, dtype=np.int64),
            quiet_until=np.array([round(self.settle_s / dt)], dtype=np.int64),
            slack_checks=np.zeros(n, dtype=np.int64),
            last_carried=np.full(n, NEVER, dtype=np.int64),
            off_checks=np.zeros(n, dtype=np.int64),
            gamma=np.zeros(n),
            error=np.zeros(n),
            scratch=np.zeros(n),
            scratch3=np.zeros(3),
            last_time=np.full(n, np.nan),
            last_vel=np.zeros((n, 3)),
            last_force=np.zeros((n, 3)),
            deficit_sum=np.zeros(n),
            tension_history=np.zeros((max(1, round(self.thrust_baseline_s / CHECK_S)), n, 3)),
            payload_est=np.zeros(3),
            distance_m=np.zeros(n),
            reach_m=np.full(n, np.nan),
            reach_var=np.zeros(n),
            vouched=np.full(n, NEVER, dtype=np.int64),
            report=make_loss_report(n),
        )
        return BoxArrays(params, state)


class MonitorParams(NamedTuple):
    """The monitor's fixed numbers."""

    enabled: bool
    check_steps: int  # control steps between two looks
    cable_checks: int  # looks a cable must stay slack among carrying ones (no geometry)
    confirm_checks: int  # looks it must stay slack, its UAV beyond its reach
    reach_gain: float  # the reach's low-pass gain per look
    reach_share: float  # of its reach: how far beyond it a UAV must be (at the least)
    drop_checks: int  # looks from carrying to slack for a drop (not a fade)
    follow_checks: int  # looks a UAV must stay off its reference
    slack_share: float  # of the team's median tension
    carry_floor_n: float  # N, the team's median tension must exceed this
    follow_error_m: float  # m, an error below this is never a loss
    follow_ratio: float  # nor one below this many times the team's median error
    thrust_limit: np.ndarray  # (n,) N, a command at or above this asks for all the thrust
    mass: np.ndarray  # (n,) kg, each airframe's
    thrust_min: np.ndarray  # (n,) N, its thrust range (a command is clipped to it)
    thrust_max: np.ndarray  # (n,) N
    thrust_deficit: float  # the CUSUM's allowance, a share of the thrust holding the UAV up
    thrust_trip: float  # its threshold (share times looks)


class MonitorState(NamedTuple):
    """The monitor's counters, scratch and report."""

    steps: np.ndarray  # (1,) int64, control steps watched (check_steps a look)
    quiet_until: np.ndarray  # (1,) int64, no loss is called before this step (settling)
    slack_checks: np.ndarray  # (n,) int64, looks slack since a drop (-1: slack by a fade)
    last_carried: np.ndarray  # (n,) int64, the last look it carried CARRY_SHARE of the median
    off_checks: np.ndarray  # (n,) int64
    gamma: np.ndarray  # (n,) N, the estimated tensions at the last look
    error: np.ndarray  # (n,) m, the tracking errors
    scratch: np.ndarray  # (n,)
    scratch3: np.ndarray  # (3,)
    last_time: np.ndarray  # (n,) s, the measurement time at UAV i's last look (NaN: none)
    last_vel: np.ndarray  # (n, 3) m/s, its velocity then
    last_force: np.ndarray  # (n, 3) N, the force its command and tension estimate predicted
    deficit_sum: np.ndarray  # (n,) the thrust-loss CUSUM
    tension_history: np.ndarray  # (L, n, 3) N, the tension estimates of the last L looks
    payload_est: np.ndarray  # (3,) m, world frame: where the cables' lines meet, this look
    distance_m: np.ndarray  # (n,) m, each UAV's distance from it
    reach_m: np.ndarray  # (n,) m, that distance low-passed while its cable carried (NaN: not yet)
    reach_var: np.ndarray  # (n,) m^2, the variance of the distance about the reach then
    vouched: np.ndarray  # (n,) int64, the last look the geometry placed it within its reach
    report: LossReport


@kernel
def _median(values, count):
    """The median of ``values[:count]`` (reordered in place), by quickselect: O(count)."""
    k = count // 2
    lo, hi = 0, count - 1
    while lo < hi:
        pivot = values[(lo + hi) // 2]
        i, j = lo, hi
        while i <= j:
            while values[i] < pivot:
                i += 1
            while values[j] > pivot:
                j -= 1
            if i <= j:
                values[i], values[j] = values[j], values[i]
                i += 1
                j -= 1
        if k <= j:
            hi = j
        elif k >= i:
            lo = i
        else:
            break
    return values[k]


@inline_kernel
def _predicted_force(mp, obs, tension_before, i, out):
    """N, world frame: the force on UAV ``i`` its last command (clipped to its thrust range,
    along its body z axis from its measured attitude) and the tension estimate
    ``tension_before`` (3,) N predict, with its weight: ``u R e3 + m g - T^`` (g along -z),
    into ``out`` (3,). Returns the part of the thrust not spent on the cable (``u - T^ . R e3``,
    N: what holds the UAV itself up) and the body z axis."""
    u = min(mp.thrust_max[i], max(mp.thrust_min[i], obs.thrust_cmd[i]))
    axis = thrust_direction_from_euler(obs.euler[i, 0], obs.euler[i, 1], obs.euler[i, 2])
    held = 0.0  # N, the tension's part along the body z axis
    for c in range(3):
        out[c] = u * axis[c] - tension_before[c]
        held += tension_before[c] * axis[c]
    out[2] -= mp.mass[i] * GRAVITY_M_S2
    return u - held, axis


@inline_kernel
def _thrust_lost(mp, ms, obs, est, i) -> bool:
    """One look of UAV ``i``'s thrust-loss CUSUM (see the module docstring); whether it has
    reached its threshold."""
    now = obs.time[0]
    force, history = ms.scratch3, ms.tension_history
    slot = ms.steps[0] // mp.check_steps % history.shape[0]  # the oldest, rewritten below
    before = ms.last_time[i]
    if math.isnan(before):  # the first look: the history is this estimate
        for k in range(history.shape[0]):
            for c in range(3):
                history[k, i, c] = est.tension[i, c]
    holding, axis = _predicted_force(mp, obs, history[slot, i], i, force)
    for c in range(3):
        history[slot, i, c] = est.tension[i, c]
    if now > before:  # NaN before the first look: no difference yet
        dt = now - before
        m = mp.mass[i]
        along = 0.0  # the measured minus the predicted force, along the body z axis
        squared = 0.0  # and its square
        for c in range(3):
            measured = m * (obs.uav_vel[i, c] - ms.last_vel[i, c]) / dt
            residual = measured - 0.5 * (force[c] + ms.last_force[i, c])
            along += residual * axis[c]
            squared += residual * residual
        # its part across that axis is what a pull from aside (a cable) explains
        shortfall = -along - math.sqrt(max(0.0, squared - along * along))
        deficit = min(1.0, shortfall / max(holding, m * GRAVITY_M_S2))
        ms.deficit_sum[i] = max(0.0, ms.deficit_sum[i] + deficit - mp.thrust_deficit)
    if now != before:  # a newer measurement (or the first)
        ms.last_time[i] = now
        for c in range(3):
            ms.last_vel[i, c] = obs.uav_vel[i, c]
            ms.last_force[i, c] = force[c]
    return ms.deficit_sum[i] >= mp.thrust_trip


@inline_kernel
def _margin_m(mp, ms, i):
    """m, how far beyond its reach UAV ``i`` must be for its cable to be surely not tied: a
    share of the reach, or four times the spread of its distance about it while it carried
    (the payload estimate's noise) if that is more."""
    return max(mp.reach_share * ms.reach_m[i], 4.0 * math.sqrt(ms.reach_var[i]))


@inline_kernel
def lines_spread(ms, est, carried):
    """How far the carrying cables' lines are from parallel: 1 less the largest eigenvalue
    of the tension-weighted mean of d d^T (d each cable's unit direction): 0 for parallel
    lines (where they meet is then not known along them), sin^2 of their angle from vertical
    for a ring of cables meeting below it."""
    m00 = m01 = m02 = m11 = m12 = m22 = 0.0
    total = 0.0
    for i in range(est.tension.shape[0]):
        g = ms.gamma[i]
        if ms.report.lost[i] or g < CARRY_SHARE * carried or g <= 0.0:
            continue
        dx, dy, dz = est.tension[i, 0] / g, est.tension[i, 1] / g, est.tension[i, 2] / g
        m00 += g * dx * dx
        m01 += g * dx * dy
        m02 += g * dx * dz
        m11 += g * dy * dy
        m12 += g * dy * dz
        m22 += g * dz * dz
        total += g
    if total <= 0.0:
        return 0.0
    # the largest eigenvalue of the symmetric 3 x 3 (Smith's trigonometric solution)
    q = (m00 + m11 + m22) / 3.0
    off = m01 * m01 + m02 * m02 + m12 * m12
    p = math.sqrt(((m00 - q) ** 2 + (m11 - q) ** 2 + (m22 - q) ** 2 + 2.0 * off) / 6.0)
    if p <= 1e-12 * total:  # a multiple of the identity
        return 1.0 - q / total
    b00, b11, b22 = (m00 - q) / p, (m11 - q) / p, (m22 - q) / p
    b01, b02, b12 = m01 / p, m02 / p, m12 / p
    det = (
        b00 * (b11 * b22 - b12 * b12)
        - b01 * (b01 * b22 - b12 * b02)
        + b02 * (b01 * b12 - b11 * b02)
    )
    angle = math.acos(min(1.0, max(-1.0, 0.5 * det))) / 3.0
    largest = q + 2.0 * p * math.cos(angle)
    return 1.0 - largest / total


@inline_kernel
def _locate_payload(mp, ms, obs, est, carried) -> bool:
    """Where the lines along the cables' tension estimates meet (``payload_est``, the least
    squares point, :func:`~tetherlift.plan.footprint.estimate_payload`), each UAV's distance
    from it, and the reaches of the carrying cables learned from it. Returns whether the
    geometry can judge a slack cable: at least two carrying cables with a learned reach, and
    the median of their distances off their reaches within half their margins (the lines
    meet where they did: a payload swinging or a plate turning can make them miss)."""
    n = obs.uav_pos.shape[0]
    if estimate_payload(obs.uav_pos, est.tension, 0.0, ms.payload_est) <= 0.0:
        return False
    spread = lines_spread(ms, est, carried)
    count = 0
    for i in range(n):
        d2 = 0.0
        for c in range(3):
            d2 += (obs.uav_pos[i, c] - ms.payload_est[c]) ** 2
        ms.distance_m[i] = math.sqrt(d2)
        if ms.report.lost[i] or ms.gamma[i] < CARRY_SHARE * carried or ms.slack_checks[i] != 0:
            continue  # only a cable that carries now tells its reach
        if not math.isnan(ms.reach_m[i]):
            off = ms.distance_m[i] - ms.reach_m[i]
            ms.scratch[count] = abs(off) / _margin_m(mp, ms, i)
            count += 1
            ms.reach_m[i] += mp.reach_gain * off
            ms.reach_var[i] += mp.reach_gain * (off * off - ms.reach_var[i])
        else:
            ms.reach_m[i] = ms.distance_m[i]
    if count < 2 or spread < LINES_SPREAD_MIN:
        return False
    return _median(ms.scratch, count) <= 0.5


@kernel
def watch_losses(mp, ms, signals) -> int:
    """One look of the loss monitor (its box of the loop; ``signals`` a
    :class:`~tetherlift.contracts.MonitorSignals`), to be called every ``check_steps``
    control steps. Returns UAV_LOST when a UAV was called lost at this look, else 0. A UAV
    is measured against the median of the team still flying (its tension, its tracking
    error), so one UAV gone wrong does not make the others look wrong, and a transient the
    whole team shares is no loss."""
    if not mp.enabled:
        return 0
    obs, est, ref = signals.obs, signals.est, signals.ref
    ms.steps[0] += mp.check_steps  # called once a look (the loop skips the steps between)
    quiet = ms.steps[0] < ms.quiet_until[0]  # the counters run; no loss is called
    n = obs.uav_pos.shape[0]
    report = ms.report
    count = 0
    for i in range(n):
        if not report.lost[i]:
            t = est.tension[i]
            ms.gamma[i] = math.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2])
            ex = ref.pos[i, 0] - obs.uav_pos[i, 0]
            ey = ref.pos[i, 1] - obs.uav_pos[i, 1]
            ez = ref.pos[i, 2] - obs.uav_pos[i, 2]
            ms.error[i] = math.sqrt(ex * ex + ey * ey + ez * ez)
            ms.scratch[count] = ms.gamma[i]
            count += 1
    if count < 3:
        return 0
    carried = _median(ms.scratch, count)
    count = 0
    for i in range(n):
        if not report.lost[i]:
            ms.scratch[count] = ms.error[i]
            count += 1
    typical_error = _median(ms.scratch, count)
    off_limit = max(mp.follow_error_m, mp.follow_ratio * typical_error)
    judged = _locate_payload(mp, ms, obs, est, carried)
    newly = False
    for i in range(n):
        if report.lost[i]:
            continue
        look = ms.steps[0] // mp.check_steps
        if ms.gamma[i] >= CARRY_SHARE * carried:
            ms.last_carried[i] = look
        if carried > mp.carry_floor_n and ms.gamma[i] < mp.slack_share * carried:
            if ms.slack_checks[i] == 0:  # a slack spell starts: after a drop, or a fade?
                dropped = look - ms.last_carried[i] <= mp.drop_checks
                ms.slack_checks[i] = 1 if dropped else -1
            elif ms.slack_checks[i] > 0:
                ms.slack_checks[i] += 1
        else:
            ms.slack_checks[i] = 0
        if ms.error[i] > off_limit and obs.thrust_cmd[i] >= mp.thrust_limit[i]:
            ms.off_checks[i] += 1
        else:
            ms.off_checks[i] = 0
        reach_known = judged and not math.isnan(ms.reach_m[i])
        beyond = reach_known and ms.distance_m[i] - ms.reach_m[i] > _margin_m(mp, ms, i)
        if reach_known and not beyond:
            ms.vouched[i] = look  # within its reach: it may be tied
        cause = CAUSE_NONE
        if _thrust_lost(mp, ms, obs, est, i):  # called in the quiet too: no transient's mark
            cause = CAUSE_THRUST_LOST
        elif quiet:
            continue
        elif ms.off_checks[i] >= mp.follow_checks:
            cause = CAUSE_NOT_FOLLOWING
        elif ms.slack_checks[i] >= mp.confirm_checks and beyond:
            cause = CAUSE_CABLE  # beyond the reach its cable had: no tied cable is slack there
        elif ms.slack_checks[i] >= mp.cable_checks and look - ms.vouched[i] >= mp.cable_checks:
            cause = CAUSE_CABLE  # slack a whole window, and never within its reach in it
        if cause:
            report.lost[i] = True
            report.cause[i] = cause
            report.detected_at_s[i] = obs.time[0]
            newly = True
    return STATUS_UAV_LOST if newly else 0

"""The numbers of a run, from its log and its scenario (the truth is allowed here).

Every metric is computed at the logged samples (every ``Scenario.log_steps`` steps). Definitions:

* ``reached_target``: at the end the UAVs' centroid is within ``target_tolerance`` of the
  target and moves slower than ``settle_speed``, and the cables carry the payload
  (``payload_carried_final``: the vertical pull of the cables over the payload's weight at
  that time, after any ``faults.payload_mass`` change, averaged over the last 5 s, at least
  0.5; a team that lost its payload has not arrived); ``arrival_time_s`` is the first time
  from which it stays within the tolerance to the end (``None`` unless it reached the
  target).
* ``outcome``: ``reached`` (the target reached with no contact of any kind, the payload
  carried), ``landed_safely`` (not reached, but after the team called a UAV
  ``not_following`` or ``thrust_lost`` the payload met the floor at most
  TOUCHDOWN_SPEED_MAX_M_S fast and rests on it at the end, and nothing touched the crew, a
  lost UAV falling onto it included: :func:`set_down_safely`) or ``failed``;
  ``touchdown_at_s`` and ``touchdown_speed_m_s`` say when and how fast the payload met the
  floor after such a call (:func:`touchdown`).
* ``min_uav_separation_m``: the smallest centre-to-centre distance of two UAVs.
* ``min_obstacle_clearance_m``: the smallest gap from a UAV's body (its ``body_radius``) to a
  cylinder's surface, in the xy plane; negative is a collision.
* ``min_cable_clearance_m``, ``min_payload_clearance_m``: the same for the cables (the
  segments from the UAVs to the payload) and the payload (``None`` without cylinders).
* ``collisions``: contact episodes of every part of the tethered system (a contact counts
  once, when it starts): ``collisions_by_kind`` splits them into ``uav_obstacle``,
  ``uav_uav``, ``cable_obstacle`` and ``payload_obstacle``
  (see :mod:`tetherlift.analysis.contacts`).
* ``obstacle_in_polygon_s``: how long some cylinder's centre was inside the UAVs' xy polygon
  (the team split around it, the failure of the paper's Fig. 4 left).
* ``payload_in_hull_fraction``: share of the samples of the planned flight with the
  payload's xy inside the convex polygon of the UAVs' xy.
* ``tension_spread_initial`` / ``_final``: (max - min) / mean of the true tension magnitudes
  (over the cables not cut, see ``faults``),
  at the first sample of the planned flight / averaged over the samples of the last 5 s.
* ``J1_initial`` / ``J1_final``: J1 of (3) of the true tensions (N^2), at the first sample
  of the planned flight / averaged over the last 5 s.

The planned flight is the part the formation planner flies: all of it, or what follows a
scripted take-off (a payload still on the floor has no tensions to share, and is not yet
carried).
* ``tracking_rms_m``: RMS of |p_i - p_i^d| over all UAVs and samples.
* ``estimator_rms_N``: RMS of |T^_i - T_i| over the UAVs still in the team after the first
  2 s (T^_i the team's estimate of cable i's tension, the air's push separated);
  ``estimator_rms_share``:
  the same over the payload's weight at the start.
* ``slack_events``: taut-to-slack transitions of any cable.
* ``stalled``, ``stalls``: whether (and how often) the planner noticed the team stalling
  short of its goal (it then routes around the cylinders); ``waypoints``: every waypoint it
  flew to before the target, given or routed (m).
* ``condition_17_margin``, ``condition_19_margin``: how far the flight-stack gains are inside
  the paper's sufficient conditions (17) and (19), for the lightest UAV (negative: not met;
  see :mod:`tetherlift.control.gains`; ``None`` for another controller).
* ``payload_swing_max_deg``, ``payload_swing_rms_deg``: the payload's swing angle about the
  formation's centroid (:func:`payload_swing_deg`) over the planned flight.
* ``payload_tilt_max_deg``, ``payload_tilt_rms_deg``: a rigid payload's tilt, the angle of
  its body z axis from the vertical, and ``payload_rate_rms_deg_s`` the RMS of its
  angular speed, over the planned flight (``None`` for a point mass).
* ``uavs_lost``: each UAV the team called lost (its number, when, why) and flew on without
  (:mod:`tetherlift.estimation.loss_monitor`), and beside each what the truth says of it:
  ``fault_at_s``, when the scenario broke that UAV, and ``delay_s``, how long the call took
  (both None for a false call: :func:`judged_loss_calls`); the centroid, the swing and the
  payload's polygon are those of the UAVs still in the team. ``false_loss_calls`` counts
  the false calls, ``missed_faults`` the UAVs broken and never called, and
  ``loss_call_delay_max_s`` is the longest delay of a true call.
* ``state_estimator`` (lab sensors): each UAV's frames rejected by the gate, its longest
  time without an accepted frame and the RMS error of its position estimate.
* ``tension_spread_mean``: the spread averaged over the planned flight; ``max_thrust_N``,
  ``mean_thrust_N``: the largest and the mean commanded thrust of any UAV;
  ``thrust_impulse_Ns``: the team's commanded thrust integrated over the flight (the effort
  the compare table ranks planners by).
* ``energy_used_wh``, ``mean_power_w``, ``endurance_s`` (one per UAV) and
  ``team_endurance_s`` (the shortest): the rotors' power by momentum theory from the
  commanded thrust, and the flight time the battery has left
  (:mod:`tetherlift.analysis.endurance`).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from tetherlift.analysis.contacts import (
    contact_episodes,
    obstacle_in_polygon,
    payload_corners,
    system_clearances,
)
from tetherlift.analysis.endurance import endurance_metrics
from tetherlift.analysis.geometry import inside_hulls
from tetherlift.control.gains import ConditionMargins
from tetherlift.estimation.loss_monitor import STOPPED_FLYING, LossCause, loss_call
from tetherlift.measures import crew_mean, tension_j1, tension_spread
from tetherlift.runlog import RunLog
from tetherlift.scenarios.config import Scenario
from tetherlift.vehicles import GRAVITY_M_S2

FINAL_WINDOW_S = 5.0
CARRIED_SHARE = 0.5  # of the payload's weight the cables must hold up for a mission to count
REST_HEIGHT_M = 0.05  # m above the floor: a payload this low rests on it
TOUCHDOWN_SPEED_MAX_M_S = 0.5  # m/s, the fastest a set-down payload may meet the floor
ESTIMATOR_SKIP_S = 2.0


def payload_mass_at(scenario: Scenario, t: np.ndarray) -> np.ndarray:
    """(K,) kg, the payload's mass at the times ``t`` (s): the scenario's, changed by its
    ``faults.payload_mass`` entries from their ``at_s`` on."""
    mass = np.full(t.shape, float(scenario.payload.mass))
    for change in sorted(scenario.faults.payload_mass, key=lambda c: c.at_s):
        mass[t >= change.at_s] = change.mass
    return mass


def uavs_lost(log: RunLog) -> list[dict]:
    """The UAVs the team called lost: their number (from 1), when (s) and why
    (:func:`~tetherlift.estimation.loss_monitor.loss_call`)."""
    out = []
    for i in np.flatnonzero(log.lost[-1]) if len(log.time) else []:
        row = int(np.argmax(log.lost[:, i]))
        out.append(loss_call(int(i), int(log.loss_cause[row, i]), float(log.time[row])))
    return out


def broken_uavs(scenario: Scenario) -> dict[int, float]:
    """s, when the scenario first breaks each UAV it breaks (by number, from 1): its rotors
    stop or its cable is released (``faults.uav_lost``), or its cable snaps
    (``faults.cable_snap``)."""
    broken: dict[int, float] = {}
    faults = scenario.faults
    for uav, at_s in [(f.uav, f.at_s) for f in faults.uav_lost] + [
        (f.cable, f.at_s) for f in faults.cable_snap
    ]:
        broken[uav] = min(broken.get(uav, math.inf), at_s)
    return broken


def judged_loss_calls(lost: list[dict], scenario: Scenario) -> list[dict]:
    """Each loss call of ``lost`` (:func:`uavs_lost`) with what the truth says of it:
    ``fault_at_s``, when the scenario first broke that UAV (its rotors, ``faults.uav_lost``,
    or its cable, ``faults.cable_snap``) at or before the call, and ``delay_s``, the call's
    time after it; both None for a false call (no fault of that UAV to call yet)."""
    broken = broken_uavs(scenario)
    judged = []
    for call in lost:
        at = broken.get(call["uav"])
        if at is not None and at > call["detected_at_s"]:
            at = None  # called before it broke
        delay = None if at is None else call["detected_at_s"] - at
        judged.append({**call, "fault_at_s": at, "delay_s": delay})
    return judged


def loss_call_metrics(calls: list[dict], scenario: Scenario) -> dict:
    """A run's loss calls in numbers (``calls`` from :func:`judged_loss_calls`):
    ``false_loss_calls``, calls with no fault to call; ``missed_faults``, UAVs the scenario
    broke that the team never called; ``loss_call_delay_max_s``, the longest delay of a
    true call (None without one)."""
    broken = set(broken_uavs(scenario))
    called = {c["uav"] for c in calls if c["fault_at_s"] is not None}
    delays = [c["delay_s"] for c in calls if c["delay_s"] is not None]
    return {
        "false_loss_calls": sum(c["fault_at_s"] is None for c in calls),
        "missed_faults": len(broken - called),
        "loss_call_delay_max_s": max(delays) if delays else None,
    }


def state_estimator_health(log: RunLog, scenario: Scenario) -> dict | None:
    """Per UAV (from UAV 1): the motion-capture frames the state estimator's gate rejected,
    the longest time it went without an accepted frame (s), and the RMS error of its position
    estimate against the truth (m, the estimate of each step against the state it was made
    from); None with ideal sensors (no estimator)."""
    if scenario.sensors.kind != "lab":
        return None
    # a row's truth is one step after the state its estimate was made from: step it back
    then = log.uav_pos - log.uav_vel * scenario.dt
    error = np.linalg.norm(log.pos_est - then, axis=2)
    return {
        "frames_rejected": [int(x) for x in log.frames_rejected[-1]],
        "fix_age_max_s": [float(x) for x in log.fix_age.max(axis=0)],
        "position_rms_m": [float(x) for x in np.sqrt(np.mean(error**2, axis=0))],
    }


def crew_contacts(clearances: dict[str, np.ndarray], lost: np.ndarray) -> int:
    """Contact episodes of every kind that involve the crew, the UAVs not in ``lost``
    (indices): the crew's UAVs, their cables and the payload against anything, and a lost UAV
    against a crew UAV (a dead UAV falling onto the crew counts); a lost UAV's own contacts
    with the cylinders, its cable's, and two lost UAVs meeting do not."""
    kept = dict(clearances)
    for kind in ("uav_obstacle", "cable_obstacle"):
        kept[kind] = clearances[kind].copy()
        kept[kind][:, lost] = np.inf
    pairs = clearances["uav_uav_pairs"]
    kept["uav_uav"] = clearances["uav_uav"].copy()
    kept["uav_uav"][:, np.isin(pairs, lost).all(axis=1)] = np.inf
    return sum(contact_episodes(kept).values())


def stopped_flying_at(lost: list[dict]) -> float | None:
    """s, the first call of a UAV that stopped flying (``not_following`` or
    ``thrust_lost``: STOPPED_FLYING), when the team began to set down; None without one."""
    stopped = {cause.name.lower() for cause in STOPPED_FLYING}
    times = [u["detected_at_s"] for u in lost if u["cause"] in stopped]
    return min(times) if times else None


def touchdown(log: RunLog, scenario: Scenario, after_s: float | None) -> dict:
    """The payload's touchdown after ``after_s`` (s): ``touchdown_at_s``, the first logged
    sample from then at which its lowest point (a rigid payload's lowest corner) is within
    REST_HEIGHT_M of the floor, and ``touchdown_speed_m_s``, its fastest speed over the
    samples of the 0.1 s up to that one (it meets the floor between two); both None without
    a floor, without ``after_s`` or if it never came down."""
    none = {"touchdown_at_s": None, "touchdown_speed_m_s": None}
    if scenario.ground is None or after_s is None:
        return none
    lowest = payload_corners(log, scenario)[:, :, 2].min(axis=1)
    low = lowest - scenario.ground.height <= REST_HEIGHT_M
    down = np.flatnonzero((log.time >= after_s) & low)
    if not down.size:
        return none
    k = int(down[0])
    window = (log.time >= log.time[k] - 0.1) & (log.time <= log.time[k])
    speed = float(np.linalg.norm(log.payload_vel[window], axis=1).max())
    return {"touchdown_at_s": float(log.time[k]), "touchdown_speed_m_s": speed}


def set_down_safely(
    log: RunLog, scenario: Scenario, clearances, lost: list[dict], landing: dict
) -> bool:
    """Whether the team set the payload down safely after a UAV stopped flying: it called
    one (:func:`stopped_flying_at`), the payload met the floor no faster than
    TOUCHDOWN_SPEED_MAX_M_S (``landing``, from :func:`touchdown`) and rests on it at the end
    (:func:`rests_on_floor`), and nothing touched the crew (:func:`crew_contacts`)."""
    if stopped_flying_at(lost) is None or landing["touchdown_speed_m_s"] is None:
        return False
    crew_untouched = crew_contacts(clearances, np.array([u["uav"] - 1 for u in lost])) == 0
    gentle = landing["touchdown_speed_m_s"] <= TOUCHDOWN_SPEED_MAX_M_S
    return gentle and rests_on_floor(log, scenario) and crew_untouched


def rests_on_floor(log: RunLog, scenario: Scenario) -> bool:
    """Whether the payload rests on the scenario's floor at the end: its lowest point (a
    rigid payload's lowest corner) within REST_HEIGHT_M of it, slower than
    ``settle_speed``, and the cables holding up less than CARRIED_SHARE of its weight (the
    floor carries the rest: a payload hung just above it does not rest)."""
    lowest = float(payload_corners(log, scenario)[-1, :, 2].min())
    weight = float(payload_mass_at(scenario, log.time[-1:])[0]) * GRAVITY_M_S2
    lifted = float(log.tension[-1, :, 2].sum()) / weight
    return (
        lowest - scenario.ground.height <= REST_HEIGHT_M
        and float(np.linalg.norm(log.payload_vel[-1])) <= scenario.settle_speed
        and lifted < CARRIED_SHARE
    )


SUCCESSES = ("reached", "landed_safely")


def mission_succeeded(metrics: dict) -> bool:
    """Whether a mission's metrics (or a campaign table's row of them) count as a success:
    it completed and its ``outcome`` is one of SUCCESSES (a table written before outcomes:
    the target reached with no contact)."""
    if not metrics.get("completed"):
        return False
    if metrics.get("outcome") is None:
        return bool(metrics.get("reached_target") and metrics.get("collisions") == 0)
    return metrics["outcome"] in SUCCESSES


def _outcome(reached: bool, contacts: int, set_down: bool) -> str:
    if reached and contacts == 0:
        return "reached"
    return "landed_safely" if set_down else "failed"


def _min_or_none(values: np.ndarray) -> float | None:
    return float(values.min()) if values.size else None


def payload_swing_deg(log: RunLog) -> np.ndarray:
    """(K,) deg, the angle between the downward vertical and the line from the UAVs'
    centroid to the payload: 0 with the payload straight below the formation."""
    drop = crew_mean(~log.lost, log.uav_pos) - log.payload_pos
    horizontal = np.linalg.norm(drop[:, :2], axis=1)
    return np.degrees(np.arctan2(horizontal, drop[:, 2]))


def payload_in_hull(log: RunLog) -> np.ndarray:
    """(K,) bool: the payload's xy inside the convex polygon of the UAVs still in the team
    (a lost UAV's point is replaced by one of theirs, which leaves their polygon as it is)."""
    xy = log.uav_pos[:, :, :2].copy()
    crew = ~log.lost
    first = np.argmax(crew, axis=1)
    stand_in = xy[np.arange(len(xy)), first]  # (K, 2)
    xy[~crew] = np.repeat(stand_in[:, None, :], xy.shape[1], axis=1)[~crew]
    return inside_hulls(xy, log.payload_pos[:, :2])


def payload_tilt_deg(log: RunLog) -> np.ndarray:
    """(K,) deg: the angle of a rigid payload's body z axis from the world's vertical."""
    x, y = log.payload_quat[:, 1], log.payload_quat[:, 2]
    return np.degrees(np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0)))


def payload_attitude_metrics(log: RunLog, scenario: Scenario, planned: np.ndarray) -> dict:
    """The rigid payload's tilt and angular speed over the planned flight (module doc)."""
    keys = ("payload_tilt_max_deg", "payload_tilt_rms_deg", "payload_rate_rms_deg_s")
    if scenario.payload.model != "rigid":
        return dict.fromkeys(keys)
    tilt = payload_tilt_deg(log)[planned]
    rate = np.degrees(np.linalg.norm(log.payload_omega[planned], axis=1))
    rms = [float(np.sqrt(np.mean(v**2))) for v in (tilt, rate)]
    return dict(zip(keys, (float(tilt.max()), *rms), strict=True))


def compute_metrics(
    log: RunLog,
    scenario: Scenario,
    wall_time_s: float,
    waypoints: list | None = None,
    margins: ConditionMargins | None = None,
) -> dict:
    """All metrics of the run as a JSON-ready dict (see the module docstring); ``waypoints``
    (m) are those the planner flew to, when known (``Flight.waypoints``); ``margins`` the
    controller's own margins of the conditions (17) and (19) (its ``margins``), when known."""
    t = log.time
    gamma = np.where(log.cable_cut, np.nan, np.linalg.norm(log.tension, axis=2))  # (K, n) N
    centroid = crew_mean(~log.lost, log.uav_pos)  # of the UAVs still in the team
    centroid_speed = np.linalg.norm(crew_mean(~log.lost, log.uav_vel), axis=1)
    off_target = np.linalg.norm(centroid - np.array(scenario.goal), axis=1)
    within = off_target <= scenario.target_tolerance
    final = t >= t[-1] - FINAL_WINDOW_S
    weight = payload_mass_at(scenario, t) * GRAVITY_M_S2  # (K,) N, after any mass change
    lifted = log.tension[:, :, 2].sum(axis=1) / weight  # (K,) share of the weight held up
    carried = float(np.mean(lifted[final]))
    reached = bool(
        within[-1] and centroid_speed[-1] <= scenario.settle_speed and carried >= CARRIED_SHARE
    )
    arrival = None
    if reached:
        outside = np.flatnonzero(~within)
        arrival = float(t[outside[-1] + 1] if outside.size else t[0])
    planned = log.planning if log.planning.any() else np.ones_like(log.planning)
    first = int(np.argmax(planned))
    clearances = system_clearances(log, scenario)
    body = scenario.airframe_array("body_radius")
    pairs = clearances["uav_uav_pairs"]
    separation = clearances["uav_uav"] + body[pairs[:, 0]] + body[pairs[:, 1]]
    episodes = contact_episodes(clearances)
    lost = judged_loss_calls(uavs_lost(log), scenario)
    landing = touchdown(log, scenario, stopped_flying_at(lost))
    sample_s = scenario.dt * scenario.log_steps
    late = t > ESTIMATOR_SKIP_S  # of the UAVs still in the team (a lost one's is moot)
    estimate_error = np.linalg.norm(log.tension_est - log.tension, axis=2)[late][~log.lost[late]]
    estimator_rms = float(np.sqrt(np.mean(estimate_error**2))) if estimate_error.size else None
    start_weight = scenario.payload.mass * GRAVITY_M_S2  # N
    tracking = np.linalg.norm(log.uav_pos - log.ref_pos, axis=2)
    simulated = float(t[-1])
    swing = payload_swing_deg(log)[planned]
    return {
        "scenario": scenario.name,
        "n_uavs": len(scenario.uavs),
        "planned_from_s": float(t[first]),
        "reached_target": reached,
        "outcome": _outcome(
            reached,
            sum(episodes.values()),
            set_down_safely(log, scenario, clearances, lost, landing),
        ),
        "payload_carried_final": carried,
        "arrival_time_s": arrival,
        "final_distance_to_target_m": float(off_target[-1]),
        "duration_s": simulated,
        "min_uav_separation_m": float(separation.min()),
        "min_obstacle_clearance_m": _min_or_none(clearances["uav_obstacle"]),
        "min_cable_clearance_m": _min_or_none(clearances["cable_obstacle"]),
        "min_payload_clearance_m": _min_or_none(clearances["payload_obstacle"]),
        "obstacle_in_polygon_s": float(obstacle_in_polygon(log).sum() * sample_s),
        "payload_in_hull_fraction": float(payload_in_hull(log)[planned].mean()),
        "tension_spread_initial": float(tension_spread(gamma[first])),
        "tension_spread_final": float(tension_spread(gamma[final]).mean()),
        "J1_initial": float(tension_j1(gamma[first])),
        "J1_final": float(tension_j1(gamma[final]).mean()),
        "tracking_rms_m": float(np.sqrt(np.mean(tracking**2))),
        "estimator_rms_N": estimator_rms,
        "estimator_rms_share": None if estimator_rms is None else estimator_rms / start_weight,
        "payload_weight_N": start_weight,
        "tension_spread_mean": float(tension_spread(gamma[planned]).mean()),
        "max_tension_N": float(np.nanmax(gamma)),
        "max_thrust_N": float(log.thrust.max()),
        "mean_thrust_N": float(log.thrust.mean()),
        "thrust_impulse_Ns": float(log.thrust.sum() * sample_s),
        **endurance_metrics(log, scenario),
        "payload_swing_max_deg": float(swing.max()),
        "payload_swing_rms_deg": float(np.sqrt(np.mean(swing**2))),
        **payload_attitude_metrics(log, scenario, planned),
        "slack_events": int(np.sum(log.taut[:-1] & ~log.taut[1:])),
        "collisions": sum(episodes.values()),
        "collisions_by_kind": episodes,
        "faults": [{"kind": "uav_lost", **f.model_dump()} for f in scenario.faults.uav_lost]
        + [{"kind": "cable_snap", **f.model_dump()} for f in scenario.faults.cable_snap]
        + [{"kind": "payload_mass", **f.model_dump()} for f in scenario.faults.payload_mass],
        "cables_cut": int(log.cable_cut[-1].sum()),
        "wind_mean_m_s": None if scenario.wind is None else list(scenario.wind.mean_m_s),
        "stalled": bool(log.stalls[-1] > 0),
        "stalls": int(log.stalls[-1]),
        "waypoints": scenario.waypoints if waypoints is None else waypoints,
        "condition_17_margin": None if margins is None else float(margins.observer_margin),
        "condition_19_margin": None
        if margins is None or margins.combined_margin is None
        else float(margins.combined_margin),
        "uavs_lost": lost,
        **loss_call_metrics(lost, scenario),
        **landing,
        "state_estimator": state_estimator_health(log, scenario),
        "wall_time_s": float(wall_time_s),
        "real_time_factor": simulated / wall_time_s if wall_time_s > 0 else math.inf,
    }


# the metrics that read the team's signals (its estimates, its reference, its loss calls,
# its planner): a log of the truth alone (a simulated fleet's) has none of them
TEAM_SIDE = (
    "planned_from_s",
    "tracking_rms_m",
    "estimator_rms_N",
    "estimator_rms_share",
    "stalled",
    "stalls",
    "waypoints",
    "uavs_lost",
    "false_loss_calls",
    "missed_faults",
    "loss_call_delay_max_s",
    "state_estimator",
    "condition_17_margin",
    "condition_19_margin",
)


def truth_metrics(log: RunLog, scenario: Scenario, wall_time_s: float) -> dict:
    """The metrics of a log of the truth alone (the simulated vehicles' own log, whose team
    side is empty): :func:`compute_metrics`, the same fields as ``tetherlift run`` writes
    (contacts by kind, the target reached, the true tensions), those of :data:`TEAM_SIDE`
    None. No loss call is known to the truth: a UAV whose cable is cut (released or
    snapped) counts out of the crew from then on, as the team's call would count it."""
    judged = replace(log, loss_cause=np.where(log.cable_cut, int(LossCause.CABLE), 0))
    metrics = compute_metrics(judged, scenario, wall_time_s)
    return {**metrics, **dict.fromkeys(TEAM_SIDE)}

"""A seeded generator of random feasible scenarios across scales and obstacle layouts, for
testing the planner on missions it was not tuned for.

Every draw has a **class** of team (its scale) and a **layout** of cylinders:

* classes: ``lab`` (UAVs of 0.04-1.5 kg, cables of 0.3-1.5 m), ``field`` (2-6 kg, 5-12 m,
  the paper's scale) and ``heavy`` (15-30 kg, 15-25 m), each team's cables within 30 % of a
  length drawn from its class (the paper's lab team spreads 1.7:1); 3 to 16 UAVs on a
  jittered ring whose radius fits the cables and the bodies, each UAV at the height that makes
  its cable just taut over the payload, which starts at rest below the ring's centre; a
  payload of 15-50 % of the spare thrust of three UAVs;
* layouts: ``clear`` (up to three cylinders beside the route), ``slim`` (a slim cylinder
  dead ahead, which passes between the UAVs unless the team goes round it as a whole),
  ``cup`` (an arc of cylinders opening towards the team, a local minimum of the potentials)
  and ``traffic`` (cylinders crossing the route, timed to meet the team).

With ``payload="rigid"`` the payload is a rigid square plate (side R, a tenth of R thick)
level below the ring, each cable tied at the edge of its top face towards its UAV (which
starts just high enough for it to be taut); the team is told nothing of it.

Lengths scale with the ring radius R: the target is 8-15 R away, cylinders are sized and
placed in units of R. The duration allows for the route at the planner's default cruise
speed (0.18 sqrt(g R)) with a margin, and the arrival tolerance is a tenth of R. The seed
picks the class (``seed % 3``) and the layout (``seed // 3 % 4``) unless they are given.
"""

from __future__ import annotations

import math

import numpy as np

from tetherlift.errors import ConfigError
from tetherlift.scenarios.config import Scenario, validate_scenario
from tetherlift.vehicles import GRAVITY_M_S2

CLASSES = {  # uav mass (kg), cable length (m), thrust to weight
    "lab": ((0.04, 1.5), (0.3, 1.5), 2.5),
    "field": ((2.0, 6.0), (5.0, 12.0), 4.0),
    "heavy": ((15.0, 30.0), (15.0, 25.0), 2.5),
}
LAYOUTS = ("clear", "slim", "cup", "traffic")
PAYLOADS = ("point", "rigid")
FAULTS = ("none", "dropout", "outliers", "wind", "cable_release", "rotor_loss", "pickup")
LOSS_MIN_UAVS = {"cable_release": 4, "rotor_loss": 5}  # three (four) left to carry on
PAYLOAD_START_M = 1.0  # the payload's start height above the ground
LENGTH_SPREAD = 0.3  # each cable within 30 % of the team's nominal length (the paper: 1.7:1)


def _airframe(mass: float, thrust_to_weight: float) -> dict:
    """A multirotor of this mass: body radius by the cube root of the mass (0.3 m at 4 kg),
    inertia and torque limits from its size and thrust."""
    body = 0.3 * (mass / 4.0) ** (1.0 / 3.0)
    thrust = thrust_to_weight * mass * GRAVITY_M_S2
    inertia = (0.25 * mass * body**2, 0.25 * mass * body**2, 0.45 * mass * body**2)
    torque = (0.15 * thrust * body, 0.15 * thrust * body, 0.05 * thrust * body)
    return {
        "mass": mass,
        "body_radius": body,
        "inertia": list(inertia),
        "thrust_to_weight": thrust_to_weight,
        "torque_max": list(torque),
    }


def _cylinders(rng, layout: str, ring: float, distance: float, cruise: float) -> list[tuple]:
    """(s, l, radius, v_s, v_l) of each cylinder in route coordinates (s along the route
    from the start centroid, l to its left, m and m/s)."""
    out = []
    if layout == "slim":
        out.append(
            (
                rng.uniform(0.4, 0.6) * distance,
                rng.uniform(-0.1, 0.1) * ring,
                rng.uniform(0.05, 0.15) * ring,
                0.0,
                0.0,
            )
        )
    elif layout == "cup":
        centre = rng.uniform(0.45, 0.6) * distance
        arc = rng.uniform(1.6, 2.0) * ring  # the team fits inside the cup
        count = int(rng.integers(5, 8))
        radius = rng.uniform(0.2, 0.3) * ring
        for a in np.linspace(-0.5 * math.pi, 0.5 * math.pi, count):
            out.append((centre + arc * math.cos(a), arc * math.sin(a), radius, 0.0, 0.0))
    elif layout == "traffic":
        for _ in range(int(rng.integers(1, 4))):
            s = rng.uniform(0.3, 0.7) * distance
            speed = rng.uniform(0.3, 0.8) * cruise
            side = rng.choice([-1.0, 1.0])
            lateral = min(speed * s / cruise, 5.0 * ring)
            out.append((s, side * lateral, rng.uniform(0.2, 0.4) * ring, 0.0, -side * speed))
    for _ in range(int(rng.integers(0, 4 if layout == "clear" else 2))):
        radius = rng.uniform(0.15, 0.4) * ring
        offset = rng.choice([-1.0, 1.0]) * (radius + ring * rng.uniform(1.6, 2.5))
        out.append((rng.uniform(0.25, 0.75) * distance, offset, radius, 0.0, 0.0))
    return out


def _fault(
    fault: str, seed: int, n: int, start_s: float, cruise_s: float, payload_kg: float
) -> dict:
    """The scenario fields of a fault class (drawn apart from the layout's stream). Every
    mission, with a fault or none, flies lab sensors seeded by the mission's seed (the noise
    differs from mission to mission)."""
    rng = np.random.default_rng([seed, 1])
    sensors = {"kind": "lab", "seed": seed}
    midway = start_s + float(rng.uniform(0.3, 0.6)) * cruise_s
    if fault == "dropout":  # 10 % of the motion-capture frames lost
        return {"sensors": sensors | {"dropout_rate": 0.1}}
    if fault == "outliers":  # 1 % of the frames start a burst 5 cm off (a marker swap)
        return {"sensors": sensors | {"outlier_rate": 0.01, "outlier_m": 0.05}}
    if fault == "wind":  # 5 m/s from a random heading, gusts of 1 m/s (0.5 vertically)
        heading = rng.uniform(0.0, 2.0 * np.pi)
        mean = [5.0 * math.cos(heading), 5.0 * math.sin(heading), 0.0]
        wind = {"mean_m_s": mean, "gust_m_s": [1.0, 1.0, 0.5], "gust_time_s": 2.0}
        return {"sensors": sensors, "wind": wind}
    if fault in LOSS_MIN_UAVS:  # one UAV's cable released, or its rotors stopped, midway
        mode = "cable" if fault == "cable_release" else "rotors"
        lost = {"uav": int(rng.integers(1, n + 1)), "at_s": midway, "mode": mode}
        fields = {"sensors": sensors, "faults": {"uav_lost": [lost]}}
        if fault == "rotor_loss":  # over a floor the team can set the payload down on
            fields["ground"] = {"height": 0.0}
        return fields
    if fault == "pickup":  # the payload's mass doubles midway (cargo picked up)
        pickup = {"at_s": midway, "mass": 2.0 * payload_kg}
        return {"sensors": sensors, "faults": {"payload_mass": [pickup]}}
    return {"sensors": sensors}  # no fault


def random_scenario(
    seed: int,
    team_class: str | None = None,
    layout: str | None = None,
    fault: str = "none",
    uav_count: int | None = None,
    payload: str = "point",
) -> Scenario:
    """A random feasible scenario; the same arguments give the same scenario. ``fault`` adds
    one of FAULTS: ``dropout`` (10 % of the motion-capture frames lost), ``outliers`` (1 % of
    the frames start a burst 5 cm off), ``wind`` (5 m/s mean and gusts), ``cable_release``
    (a UAV of at least four releases its cable 30-60 % of the way), ``rotor_loss`` (a UAV of
    at least five loses its rotors there) or ``pickup`` (the payload's mass doubles there).
    Every mission flies lab sensors seeded by ``seed``.
    ``uav_count`` replaces the drawn team size (3-16) with a given one (3-4096), for swarms
    (at least the fault's LOSS_MIN_UAVS; a drawn size is raised to it).
    ``payload`` is ``point`` (the paper's) or ``rigid`` (a plate, see the module docstring;
    everything else is drawn as for the point mass)."""
    team_class = ("lab", "field", "heavy")[seed % 3] if team_class is None else team_class
    layout = LAYOUTS[(seed // 3) % 4] if layout is None else layout
    if team_class not in CLASSES:
        raise ConfigError(f"team_class: one of {', '.join(CLASSES)}, got {team_class!r}")
    if layout not in LAYOUTS:
        raise ConfigError(f"layout: one of {', '.join(LAYOUTS)}, got {layout!r}")
    if fault not in FAULTS:
        raise ConfigError(f"fault: one of {', '.join(FAULTS)}, got {fault!r}")
    if payload not in PAYLOADS:
        raise ConfigError(f"payload: one of {', '.join(PAYLOADS)}, got {payload!r}")
    rng = np.random.default_rng(seed)
    (mass_lo, mass_hi), (cable_lo, cable_hi), thrust_to_weight = CLASSES[team_class]
    n = int(rng.integers(3, 17))
    least = LOSS_MIN_UAVS.get(fault, 3)
    if uav_count is not None:
        if not 3 <= uav_count <= 4096:
            raise ConfigError(f"uav_count: must be in [3, 4096], got {uav_count}")
        if uav_count < least:
            raise ConfigError(
                f"uav_count: fault {fault!r} needs {least} UAVs or more (one is lost), got "
                f"{uav_count}"
            )
        n = int(uav_count)
    n = max(n, least)
    mass = float(math.exp(rng.uniform(math.log(mass_lo), math.log(mass_hi))))
    uav = _airframe(mass, thrust_to_weight)
    # neighbours at least four body radii apart: the ring needs that radius, the cables more
    ring_min = 2.0 * uav["body_radius"] / math.sin(math.pi / n)
    shortest = ring_min / (0.7 * (1.0 - LENGTH_SPREAD))  # the nominal whose shortest fits
    nominal = rng.uniform(max(cable_lo, shortest), max(cable_hi, 1.2 * shortest))
    lengths = nominal * rng.uniform(1.0 - LENGTH_SPREAD, 1.0 + LENGTH_SPREAD, n)
    ring = float(rng.uniform(max(0.4 * lengths.min(), ring_min), 0.7 * lengths.min()))
    angle = 2.0 * np.pi * np.arange(n) / n + rng.uniform(-0.1, 0.1, n) * 2.0 * np.pi / n
    radius = ring * (1.0 + rng.uniform(-0.05, 0.05, n))
    # each UAV just high enough over the payload (1 m up, below the ring's centre) for its
    # cable to be taut: the payload hangs at the centre of the formation, on every cable
    xy = np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=1)
    altitude = PAYLOAD_START_M + np.sqrt(lengths**2 - radius**2)
    body = {}
    if payload == "rigid":  # a plate, each cable tied at the edge of its top towards its UAV
        half = 0.5 * ring
        edge = xy / np.max(np.abs(xy), axis=1, keepdims=True) * half
        top = 0.05 * ring
        attachments = np.column_stack([edge, np.full(n, top)])
        reach = np.linalg.norm(xy - edge, axis=1)
        altitude = PAYLOAD_START_M + top + np.sqrt(lengths**2 - reach**2)
        body = {
            "model": "rigid",
            "size": [ring, ring, 2.0 * top],
            "attachments": attachments.tolist(),
            "position": [0.0, 0.0, PAYLOAD_START_M],
            "euler": [0.0, 0.0, 0.0],
        }
    uavs = np.column_stack([xy, altitude])
    height = float(altitude.mean())
    # the static tensions of a point mass on more than three cables are not unique (the
    # simulator may load three): those UAVs alone must lift it with margin
    payload_kg = float(rng.uniform(0.15, 0.5) * 3 * mass * (thrust_to_weight - 1.0))
    cruise = 0.18 * math.sqrt(GRAVITY_M_S2 * ring)
    distance = float(rng.uniform(8.0, 15.0) * ring)
    heading = rng.uniform(0.0, 2.0 * np.pi)
    route = np.array([math.cos(heading), math.sin(heading)])
    left = np.array([-route[1], route[0]])
    obstacles = []
    for s, lateral, r, v_s, v_l in _cylinders(rng, layout, ring, distance, cruise):
        centre = s * route + lateral * left
        if min(np.linalg.norm(centre), np.linalg.norm(centre - distance * route)) < r + 1.6 * ring:
            continue  # clear of the start and the target
        velocity = v_s * route + v_l * left
        obstacles.append({"center": centre.tolist(), "radius": r, "velocity": velocity.tolist()})
    target = [*(distance * route), height + float(rng.uniform(-0.1, 0.3)) * ring]
    suffix = "" if fault == "none" else f"-{fault}"
    return validate_scenario(
        {
            "name": f"random-{seed}{suffix}",
            "description": f"random {team_class} team, {layout} layout, seed {seed}"
            + ("" if fault == "none" else f", fault {fault}"),
            "duration": 1.6 * distance / cruise + 20.0 * ring / cruise + 10.0,
            "uav": uav,
            "uavs": uavs.tolist(),
            "payload": {"mass": payload_kg, **body},
            "cables": {"lengths": lengths.tolist()},
            "obstacles": obstacles,
            "target": target,
            "target_tolerance": 0.1 * ring,
            "settle_speed": 0.05 * cruise,
            "hold": 3.0,
            **_fault(fault, seed, n, 3.0, distance / cruise, payload_kg),
        },
        source=f"random-{seed}",
    )

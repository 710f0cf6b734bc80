"""A flight over MAVLink as an MCAP file for Foxglove (``fly.mcap``), the same kind of file
as a run's ``log.mcap`` (:mod:`tetherlift.analysis.mcap_log`), of the team's side only:

* ``/scene`` (``foxglove.SceneUpdate``): each vehicle a sphere of its body radius at its
  reported position and attitude, its reference a small green sphere, its tension estimate
  a line from the vehicle along the estimated pull, one metre per vehicle weight, coloured
  blue (no pull) to red (the flight's highest estimate); the cylinders where the team
  placed them, the waypoints and the target; at most ``SCENE_HZ`` frames per second;
* ``/uavs`` (``tetherlift.FlightUavs``): per vehicle (from 1) its reported position,
  velocity and attitude, the reference, the desired attitude, the tension estimate, the
  controller's thrust and the setpoint's normalised thrust; one message per flown step;
* ``/events`` (``foxglove.Log``): the bridge's events (connected, armed, holding and why,
  landing), a hold at level WARNING.

Times are seconds since the bridge started (a flown step at its flight time plus
``FlightRecord.armed_at_s``), in nanoseconds. Frame ``world`` (ENU, metres).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tetherlift.analysis.mcap_log import (
    INTEGER,
    NUMBER,
    SCENE_SCHEMA,
    STRING,
    UAV_POSE_FIELDS,
    VECTOR,
    McapChannels,
    array_schema,
    color,
    entity,
    line_entity,
    object_schema,
    pose,
    scene_top_m,
    stamp,
    uav_entity,
    vector,
    world_entities,
)
from tetherlift.analysis.scene import scene_rows, tension_rgba
from tetherlift.cylinders import CylinderTracks
from tetherlift.vehicles import GRAVITY_M_S2

_FLIGHT_UAV = object_schema(
    **UAV_POSE_FIELDS,
    roll_d_rad=NUMBER,
    pitch_d_rad=NUMBER,
    yaw_d_rad=NUMBER,
    tension_est_N=VECTOR,
    thrust_N=NUMBER,
    thrust_setpoint=NUMBER,
)
FLIGHT_UAVS_SCHEMA = object_schema(
    "tetherlift.FlightUavs",
    "per vehicle, numbered from 1, as the team saw and commanded it; SI units, ENU world",
    time_s=NUMBER,
    uavs=array_schema(_FLIGHT_UAV),
)
LOG_SCHEMA = object_schema(
    "foxglove.Log",
    timestamp=object_schema(sec=INTEGER, nsec=INTEGER),
    level=INTEGER,
    message=STRING,
    name=STRING,
    file=STRING,
    line=INTEGER,
)
INFO, WARNING = 2, 3  # foxglove.Log levels


def _uav_rows(a: dict, k: int) -> list[dict]:
    """Step k's ``/uavs`` entries from the flight log's arrays."""
    rows = []
    for i in range(a["pos"].shape[1]):
        roll, pitch, yaw = (float(v) for v in a["euler"][k, i])
        roll_d, pitch_d, yaw_d = (float(v) for v in a["euler_d"][k, i])
        rows.append(
            {
                "uav": i + 1,
                "position_m": vector(a["pos"][k, i]),
                "velocity_m_s": vector(a["vel"][k, i]),
                "reference_m": vector(a["ref"][k, i]),
                "roll_rad": roll,
                "pitch_rad": pitch,
                "yaw_rad": yaw,
                "roll_d_rad": roll_d,
                "pitch_d_rad": pitch_d,
                "yaw_d_rad": yaw_d,
                "tension_est_N": vector(a["tension_est"][k, i]),
                "thrust_N": float(a["thrust"][k, i]),
                "thrust_setpoint": float(a["normalised"][k, i]),
            }
        )
    return rows


def write_flight_mcap(path: Path, flight_log, record, scenario) -> Path:
    """Write ``path`` from a :class:`~tetherlift.mavlink.flight_log.FlightLog`, the bridge's
    :class:`~tetherlift.mavlink.bridge.FlightRecord` and the scenario (its airframes,
    cylinders, waypoints and target); returns it."""
    team = scenario.team()
    radius, weight = team.body_radius, team.mass * GRAVITY_M_S2
    time = np.array(flight_log.time)
    offset = 0.0 if record.armed_at_s is None else float(record.armed_at_s)
    a = {name: np.array(rows) for name, rows in flight_log.rows.items()}
    pull = np.linalg.norm(a["tension_est"], axis=2) if len(time) else np.zeros((0, team.n))
    highest = max(float(pull.max()), 1e-9) if pull.size else 1.0
    tracks = CylinderTracks.from_specs(scenario.obstacles)
    here = np.zeros((len(scenario.obstacles), 2))
    top = scene_top_m(a["pos"][:, :, 2]) if len(time) else 1.5
    mark = 2.0 * float(np.mean(radius))
    schemas = {"/scene": SCENE_SCHEMA, "/uavs": FLIGHT_UAVS_SCHEMA, "/events": LOG_SCHEMA}
    with open(path, "wb") as stream:
        mcap = McapChannels(stream, schemas)
        for k in scene_rows(time):
            t = offset + float(time[k])
            entities = []
            for i in range(team.n):
                position = a["pos"][k, i]
                entities.append(uav_entity(t, i, position, a["euler"][k, i], radius[i]))
                ball = {"pose": pose(a["ref"][k, i]), "size": vector([radius[i]] * 3)}
                ball["color"] = color(0.2, 0.7, 0.2, 0.6)
                entities.append(entity(t, f"ref{i + 1}", spheres=[ball]))
                end = position + a["tension_est"][k, i] / weight[i]  # 1 m per own weight
                rgba = tension_rgba(pull[k, i], highest)
                entities.append(line_entity(t, f"tension_est{i + 1}", position, end, rgba))
            tracks.centers(float(time[k]), here)
            entities += world_entities(t, scenario, here, top, mark)
            mcap.put("/scene", t, {"deletions": [], "entities": entities})
        for k, t in enumerate(time):
            message = {"time_s": offset + float(t), "uavs": _uav_rows(a, k)}
            mcap.put("/uavs", offset + float(t), message)
        for t, text in record.events:
            level = WARNING if text.startswith("holding") else INFO
            log = {"timestamp": stamp(t), "level": level, "message": text}
            mcap.put("/events", t, {**log, "name": "tetherlift fly", "file": "", "line": 0})
        mcap.finish()
    return path

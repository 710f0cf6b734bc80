"""The run as an MCAP file for Foxglove (``log.mcap``), written with the ``mcap`` package.

Messages are JSON with a JSON Schema per channel; the 3D channels use Foxglove's well-known
schema names so that its 3D panel draws them, the others are plain records for its plots:

* ``/scene`` (``foxglove.SceneUpdate``): each UAV a sphere of its body radius with its
  attitude, each cable a line from its UAV to the payload coloured by its tension (blue
  slack, red at the run's highest tension), the payload a cube, each cylinder a cylinder
  (5 m tall per 1 m of radius at least, 1.5 times the highest UAV altitude), the target and
  the waypoints as spheres; at most ``SCENE_HZ`` frames per second;
* ``/uavs`` (``tetherlift.Uavs``): per UAV (numbered from 1) its position, velocity, attitude,
  desired position, true and estimated tension magnitude, thrust, taut flag;
* ``/system`` (``tetherlift.System``): the payload's position and swing, the spread of the
  tensions, J1 and J2, the contacts in force; one message per logged sample.

Times are the simulated time from 0, in nanoseconds. Frames: ``world`` (z up, metres).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from mcap.writer import Writer

from tetherlift.analysis.contacts import KINDS, system_clearances
from tetherlift.analysis.metrics import payload_swing_deg, tension_spread
from tetherlift.rotations import quat_from_euler
from tetherlift.runlog import RunLog
from tetherlift.scenarios.config import Scenario

SCENE_HZ = 30.0
NS = 1_000_000_000

_VECTOR = {
    "type": "object",
    "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}},
}
_QUATERNION = {
    "type": "object",
    "properties": {k: {"type": "number"} for k in ("x", "y", "z", "w")},
}
_COLOR = {"type": "object", "properties": {k: {"type": "number"} for k in ("r", "g", "b", "a")}}
_POSE = {"type": "object", "properties": {"position": _VECTOR, "orientation": _QUATERNION}}
_TIME = {
    "type": "object",
    "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}},
}
_PRIMITIVE = {
    "type": "object",
    "properties": {"pose": _POSE, "size": _VECTOR, "color": _COLOR},
}
_LINE = {
    "type": "object",
    "properties": {
        "type": {"type": "integer"},
        "pose": _POSE,
        "thickness": {"type": "number"},
        "scale_invariant": {"type": "boolean"},
        "points": {"type": "array", "items": _VECTOR},
        "color": _COLOR,
        "colors": {"type": "array", "items": _COLOR},
        "indices": {"type": "array", "items": {"type": "integer"}},
    },
}
SCENE_SCHEMA = {
    "title": "foxglove.SceneUpdate",
    "type": "object",
    "properties": {
        "deletions": {"type": "array"},
        "entities": {
            "type": "array",
            "items": {
                "type": "object",
                "properties": {
                    "timestamp": _TIME,
                    "frame_id": {"type": "string"},
                    "id": {"type": "string"},
                    "lifetime": _TIME,
                    "frame_locked": {"type": "boolean"},
                    "metadata": {"type": "array"},
                    "spheres": {"type": "array", "items": _PRIMITIVE},
                    "cubes": {"type": "array", "items": _PRIMITIVE},
                    "cylinders": {"type": "array", "items": _PRIMITIVE},
                    "lines": {"type": "array", "items": _LINE},
                    "arrows": {"type": "array"},
                    "triangles": {"type": "array"},
                    "texts": {"type": "array"},
                    "models": {"type": "array"},
                },
            },
        },
    },
}
_NUMBERS = {"type": "array", "items": {"type": "number"}}
UAVS_SCHEMA = {
    "title": "tetherlift.Uavs",
    "description": "per UAV, numbered from 1; SI units, world frame",
    "type": "object",
    "properties": {
        "time_s": {"type": "number"},
        "uavs": {
            "type": "array",
            "items": {
                "type": "object",
                "properties": {
                    "uav": {"type": "integer"},
                    "position_m": _VECTOR,
                    "velocity_m_s": _VECTOR,
                    "reference_m": _VECTOR,
                    "roll_rad": {"type": "number"},
                    "pitch_rad": {"type": "number"},
                    "yaw_rad": {"type": "number"},
                    "tension_N": {"type": "number"},
                    "tension_est_N": {"type": "number"},
                    "thrust_N": {"type": "number"},
                    "taut": {"type": "boolean"},
                },
            },
        },
    },
}
SYSTEM_SCHEMA = {
    "title": "tetherlift.System",
    "description": "the tethered system as a whole; SI units, world frame",
    "type": "object",
    "properties": {
        "time_s": {"type": "number"},
        "payload_m": _VECTOR,
        "payload_swing_deg": {"type": "number"},
        "tension_spread": {"type": "number"},
        "J1_est_N2": {"type": "number"},
        "J2_m2_s": {"type": "number"},
        "contacts": {"type": "object", "properties": {k: {"type": "integer"} for k in KINDS}},
        "tensions_N": _NUMBERS,
    },
}


def _vec(v) -> dict:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def _stamp(t: float) -> dict:
    ns = round(float(t) * NS)
    return {"sec": ns // NS, "nsec": ns % NS}


def _pose(position, quat=(1.0, 0.0, 0.0, 0.0)) -> dict:
    w, x, y, z = (float(q) for q in quat)
    return {"position": _vec(position), "orientation": {"x": x, "y": y, "z": z, "w": w}}


def _color(r: float, g: float, b: float, a: float = 1.0) -> dict:
    return {"r": r, "g": g, "b": b, "a": a}


def _tension_colour(fraction: float) -> dict:
    """Blue (slack) to red (the run's highest tension)."""
    f = float(np.clip(fraction, 0.0, 1.0))
    return _color(f, 0.2, 1.0 - f)


def _entity(t: float, entity_id: str, **shapes) -> dict:
    entity = {
        "timestamp": _stamp(t),
        "frame_id": "world",
        "id": entity_id,
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": False,
        "metadata": [],
        **{k: [] for k in ("spheres", "cubes", "cylinders", "lines")},
        **{k: [] for k in ("arrows", "triangles", "texts", "models")},
    }
    entity.update(shapes)
    return entity


def scene_rows(log: RunLog) -> np.ndarray:
    """The logged samples drawn in ``/scene``: at most SCENE_HZ per second, the last one
    included."""
    if len(log.time) < 2:
        return np.arange(len(log.time))
    step = max(1, round(1.0 / (SCENE_HZ * float(log.time[1] - log.time[0]))))
    return np.unique(np.append(np.arange(0, len(log.time), step), len(log.time) - 1))


def scene_update(log: RunLog, scenario: Scenario, k: int, tension_max_N: float) -> dict:
    """The ``foxglove.SceneUpdate`` of logged sample k."""
    t = float(log.time[k])
    bodies = scenario.airframe_array("body_radius")
    body = float(bodies.mean())  # the size of the marks
    gamma = np.linalg.norm(log.tension[k], axis=1)
    entities = []
    for i in range(log.uav_pos.shape[1]):
        quat = quat_from_euler(*log.euler[k, i])
        sphere = {"pose": _pose(log.uav_pos[k, i], quat), "size": _vec([2 * bodies[i]] * 3)}
        sphere["color"] = _color(0.1, 0.1, 0.1)
        entities.append(_entity(t, f"uav{i + 1}", spheres=[sphere]))
        if not log.cable_cut[k, i]:
            line = {
                "type": 0,
                "pose": _pose((0.0, 0.0, 0.0)),
                "thickness": 2.0,
                "scale_invariant": True,
                "points": [_vec(log.uav_pos[k, i]), _vec(log.payload_pos[k])],
                "color": _tension_colour(gamma[i] / tension_max_N),
                "colors": [],
                "indices": [],
            }
            entities.append(_entity(t, f"cable{i + 1}", lines=[line]))
    cube = {"pose": _pose(log.payload_pos[k]), "size": _vec([max(body, 0.05)] * 3)}
    cube["color"] = _color(0.9, 0.6, 0.1)
    entities.append(_entity(t, "payload", cubes=[cube]))
    top = 1.5 * max(float(log.uav_pos[:, :, 2].max()), 1.0)
    for j, spec in enumerate(scenario.obstacles):
        centre = (*log.obstacle_center[k, j], 0.5 * top)
        size = _vec((2 * spec.radius, 2 * spec.radius, top))
        cylinder = {"pose": _pose(centre), "size": size, "color": _color(0.5, 0.5, 0.5, 0.6)}
        entities.append(_entity(t, f"obstacle{j + 1}", cylinders=[cylinder]))
    marks = [*scenario.waypoints, scenario.goal]
    for w, point in enumerate(marks):
        colour = _color(0.9, 0.1, 0.2) if w == len(marks) - 1 else _color(0.2, 0.7, 0.2)
        mark = {"pose": _pose(point), "size": _vec([2 * body] * 3), "color": colour}
        name = "target" if w == len(marks) - 1 else f"waypoint{w + 1}"
        entities.append(_entity(t, name, spheres=[mark]))
    return {"deletions": [], "entities": entities}


def write_mcap(path: Path, log: RunLog, scenario: Scenario) -> Path:
    """Write ``path`` (see the module docstring); returns it."""
    gamma = np.linalg.norm(log.tension, axis=2)
    gamma_est = np.linalg.norm(log.tension_est, axis=2)
    tension_max = max(float(gamma.max()), 1e-9)
    swing = payload_swing_deg(log)
    clearances = system_clearances(log, scenario)
    contacts = {kind: (clearances[kind] < 0.0).reshape(len(log.time), -1).sum(1) for kind in KINDS}
    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start(profile="", library="tetherlift")
        channels = {}
        for topic, schema in (("/scene", SCENE_SCHEMA), ("/uavs", UAVS_SCHEMA)):
            sid = writer.register_schema(schema["title"], "jsonschema", json.dumps(schema).encode())
            channels[topic] = writer.register_channel(topic, "json", sid)
        sid = writer.register_schema(
            SYSTEM_SCHEMA["title"], "jsonschema", json.dumps(SYSTEM_SCHEMA).encode()
        )
        channels["/system"] = writer.register_channel("/system", "json", sid)

        def put(topic: str, t: float, message: dict) -> None:
            ns = round(float(t) * NS)
            data = json.dumps(message, separators=(",", ":")).encode()
            writer.add_message(channels[topic], log_time=ns, data=data, publish_time=ns)

        for k in scene_rows(log):
            put("/scene", float(log.time[k]), scene_update(log, scenario, int(k), tension_max))
        for k, t in enumerate(log.time):
            uavs = [
                {
                    "uav": i + 1,
                    "position_m": _vec(log.uav_pos[k, i]),
                    "velocity_m_s": _vec(log.uav_vel[k, i]),
                    "reference_m": _vec(log.ref_pos[k, i]),
                    "roll_rad": float(log.euler[k, i, 0]),
                    "pitch_rad": float(log.euler[k, i, 1]),
                    "yaw_rad": float(log.euler[k, i, 2]),
                    "tension_N": float(gamma[k, i]),
                    "tension_est_N": float(gamma_est[k, i]),
                    "thrust_N": float(log.thrust[k, i]),
                    "taut": bool(log.taut[k, i]),
                }
                for i in range(log.uav_pos.shape[1])
            ]
            put("/uavs", float(t), {"time_s": float(t), "uavs": uavs})
            system = {
                "time_s": float(t),
                "payload_m": _vec(log.payload_pos[k]),
                "payload_swing_deg": float(swing[k]),
                "tension_spread": float(tension_spread(gamma[k])),
                "J1_est_N2": float(log.cost[k, 0]),
                "J2_m2_s": float(log.cost[k, 1]),
                "contacts": {kind: int(contacts[kind][k]) for kind in KINDS},
                "tensions_N": [float(g) for g in gamma[k]],
            }
            put("/system", float(t), system)
        writer.finish()
    return path

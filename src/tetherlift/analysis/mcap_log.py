"""The run as an MCAP file for Foxglove (``log.mcap``), written with the ``mcap`` package.

Messages are JSON with a JSON Schema per channel; the 3D channels use Foxglove's well-known
schema names so that its 3D panel draws them, the others are plain records for its plots:

* ``/scene`` (``foxglove.SceneUpdate``): each UAV a sphere of its body radius with its
  attitude, each cable a line from its UAV to the payload coloured by its tension (blue
  slack, red at the run's highest tension), the payload a cube, each cylinder a cylinder
  (5 m tall per 1 m of radius at least, 1.5 times the highest UAV altitude), the target and
  the waypoints as spheres; at most ``SCENE_HZ`` frames per second
  (:mod:`tetherlift.analysis.scene`);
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

from tetherlift.analysis.contacts import KINDS, contacts_per_sample, system_clearances
from tetherlift.analysis.metrics import payload_swing_deg, tension_spread
from tetherlift.analysis.scene import scene_rows, tension_rgba
from tetherlift.contracts import CostTerm
from tetherlift.rotations import quat_from_euler
from tetherlift.runlog import RunLog
from tetherlift.scenarios.config import Scenario

NS = 1_000_000_000

NUMBER, INTEGER, BOOLEAN, STRING = ({"type": t} for t in ("number", "integer", "boolean", "string"))


def _object(title: str | None = None, description: str | None = None, **properties) -> dict:
    """A JSON Schema object with these properties (and a title and description, if given)."""
    named = {"title": title, "description": description}
    return {**{k: v for k, v in named.items() if v}, "type": "object", "properties": properties}


def _array(items: dict | None = None) -> dict:
    return {"type": "array"} if items is None else {"type": "array", "items": items}


_VECTOR = _object(x=NUMBER, y=NUMBER, z=NUMBER)
_COLOR = _object(r=NUMBER, g=NUMBER, b=NUMBER, a=NUMBER)
_POSE = _object(position=_VECTOR, orientation=_object(x=NUMBER, y=NUMBER, z=NUMBER, w=NUMBER))
_TIME = _object(sec=INTEGER, nsec=INTEGER)
_PRIMITIVE = _object(pose=_POSE, size=_VECTOR, color=_COLOR)
_LINE = _object(
    type=INTEGER,
    pose=_POSE,
    thickness=NUMBER,
    scale_invariant=BOOLEAN,
    points=_array(_VECTOR),
    color=_COLOR,
    colors=_array(_COLOR),
    indices=_array(INTEGER),
)
_ENTITY = _object(
    timestamp=_TIME,
    frame_id=STRING,
    id=STRING,
    lifetime=_TIME,
    frame_locked=BOOLEAN,
    metadata=_array(),
    spheres=_array(_PRIMITIVE),
    cubes=_array(_PRIMITIVE),
    cylinders=_array(_PRIMITIVE),
    lines=_array(_LINE),
    arrows=_array(),
    triangles=_array(),
    texts=_array(),
    models=_array(),
)
SCENE_SCHEMA = _object("foxglove.SceneUpdate", deletions=_array(), entities=_array(_ENTITY))
_UAV = _object(
    uav=INTEGER,
    position_m=_VECTOR,
    velocity_m_s=_VECTOR,
    reference_m=_VECTOR,
    roll_rad=NUMBER,
    pitch_rad=NUMBER,
    yaw_rad=NUMBER,
    tension_N=NUMBER,
    tension_est_N=NUMBER,
    thrust_N=NUMBER,
    taut=BOOLEAN,
)
UAVS_SCHEMA = _object(
    "tetherlift.Uavs",
    "per UAV, numbered from 1; SI units, world frame",
    time_s=NUMBER,
    uavs=_array(_UAV),
)
SYSTEM_SCHEMA = _object(
    "tetherlift.System",
    "the tethered system as a whole; SI units, world frame",
    time_s=NUMBER,
    payload_m=_VECTOR,
    payload_swing_deg=NUMBER,
    tension_spread=NUMBER,
    J1_est_N2=NUMBER,
    J2_m2_s=NUMBER,
    contacts=_object(**dict.fromkeys(KINDS, INTEGER)),
    tensions_N=_array(NUMBER),
)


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
                "color": _color(*tension_rgba(gamma[i], tension_max_N)),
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
    contacts = contacts_per_sample(system_clearances(log, scenario))
    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start(profile="", library="tetherlift")
        channels = {}
        topics = (("/scene", SCENE_SCHEMA), ("/uavs", UAVS_SCHEMA), ("/system", SYSTEM_SCHEMA))
        for topic, schema in topics:
            sid = writer.register_schema(schema["title"], "jsonschema", json.dumps(schema).encode())
            channels[topic] = writer.register_channel(topic, "json", sid)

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
                "J1_est_N2": float(log.cost[k, CostTerm.J1_EST]),
                "J2_m2_s": float(log.cost[k, CostTerm.J2]),
                "contacts": {kind: int(contacts[kind][k]) for kind in KINDS},
                "tensions_N": [float(g) for g in gamma[k]],
            }
            put("/system", float(t), system)
        writer.finish()
    return path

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
from tetherlift.analysis.metrics import payload_swing_deg
from tetherlift.analysis.scene import scene_rows, tension_rgba
from tetherlift.contracts import CostTerm
from tetherlift.measures import tension_spread
from tetherlift.rotations import quat_from_euler
from tetherlift.runlog import RunLog
from tetherlift.scenarios.config import Scenario

NS = 1_000_000_000

NUMBER, INTEGER, BOOLEAN, STRING = ({"type": t} for t in ("number", "integer", "boolean", "string"))


def object_schema(title: str | None = None, description: str | None = None, **properties) -> dict:
    """A JSON Schema object with these properties (and a title and description, if given)."""
    named = {"title": title, "description": description}
    return {**{k: v for k, v in named.items() if v}, "type": "object", "properties": properties}


def array_schema(items: dict | None = None) -> dict:
    """A JSON Schema array (of ``items``, if given)."""
    return {"type": "array"} if items is None else {"type": "array", "items": items}


VECTOR = object_schema(x=NUMBER, y=NUMBER, z=NUMBER)
_COLOR = object_schema(r=NUMBER, g=NUMBER, b=NUMBER, a=NUMBER)
_POSE = object_schema(
    position=VECTOR, orientation=object_schema(x=NUMBER, y=NUMBER, z=NUMBER, w=NUMBER)
)
_TIME = object_schema(sec=INTEGER, nsec=INTEGER)
_PRIMITIVE = object_schema(pose=_POSE, size=VECTOR, color=_COLOR)
_LINE = object_schema(
    type=INTEGER,
    pose=_POSE,
    thickness=NUMBER,
    scale_invariant=BOOLEAN,
    points=array_schema(VECTOR),
    color=_COLOR,
    colors=array_schema(_COLOR),
    indices=array_schema(INTEGER),
)
_ENTITY = object_schema(
    timestamp=_TIME,
    frame_id=STRING,
    id=STRING,
    lifetime=_TIME,
    frame_locked=BOOLEAN,
    metadata=array_schema(),
    spheres=array_schema(_PRIMITIVE),
    cubes=array_schema(_PRIMITIVE),
    cylinders=array_schema(_PRIMITIVE),
    lines=array_schema(_LINE),
    arrows=array_schema(),
    triangles=array_schema(),
    texts=array_schema(),
    models=array_schema(),
)
SCENE_SCHEMA = object_schema(
    "foxglove.SceneUpdate", deletions=array_schema(), entities=array_schema(_ENTITY)
)
UAV_POSE_FIELDS = {  # what every per-UAV record starts with (SI units, world frame)
    "uav": INTEGER,
    "position_m": VECTOR,
    "velocity_m_s": VECTOR,
    "reference_m": VECTOR,
    "roll_rad": NUMBER,
    "pitch_rad": NUMBER,
    "yaw_rad": NUMBER,
}
_UAV = object_schema(
    **UAV_POSE_FIELDS,
    tension_N=NUMBER,
    tension_est_N=NUMBER,
    thrust_N=NUMBER,
    taut=BOOLEAN,
)
UAVS_SCHEMA = object_schema(
    "tetherlift.Uavs",
    "per UAV, numbered from 1; SI units, world frame",
    time_s=NUMBER,
    uavs=array_schema(_UAV),
)
SYSTEM_SCHEMA = object_schema(
    "tetherlift.System",
    "the tethered system as a whole; SI units, world frame",
    time_s=NUMBER,
    payload_m=VECTOR,
    payload_swing_deg=NUMBER,
    tension_spread=NUMBER,
    J1_est_N2=NUMBER,
    J2_m2_s=NUMBER,
    contacts=object_schema(**dict.fromkeys(KINDS, INTEGER)),
    tensions_N=array_schema(NUMBER),
)


def vector(v) -> dict:
    """A Foxglove Vector3 from three numbers."""
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def stamp(t: float) -> dict:
    """A Foxglove Time from seconds."""
    ns = round(float(t) * NS)
    return {"sec": ns // NS, "nsec": ns % NS}


def pose(position, quat=(1.0, 0.0, 0.0, 0.0)) -> dict:
    """A Foxglove Pose from a position (m) and a (w, x, y, z) quaternion."""
    w, x, y, z = (float(q) for q in quat)
    return {"position": vector(position), "orientation": {"x": x, "y": y, "z": z, "w": w}}


def color(r: float, g: float, b: float, a: float = 1.0) -> dict:
    """A Foxglove Color, each channel in [0, 1]."""
    return {"r": r, "g": g, "b": b, "a": a}


def entity(t: float, entity_id: str, **shapes) -> dict:
    """A Foxglove SceneEntity at time ``t`` (s) in frame ``world`` with these ``shapes``
    (``spheres=[...]``, ``lines=[...]``, ...), every other shape list empty."""
    record = {
        "timestamp": stamp(t),
        "frame_id": "world",
        "id": entity_id,
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": False,
        "metadata": [],
        **{k: [] for k in ("spheres", "cubes", "cylinders", "lines")},
        **{k: [] for k in ("arrows", "triangles", "texts", "models")},
    }
    record.update(shapes)
    return record


def uav_entity(t: float, i: int, position, euler, radius_m: float) -> dict:
    """UAV ``i`` (from 0) as a dark sphere of its body radius, with its attitude (ZYX Euler)."""
    sphere = {"pose": pose(position, quat_from_euler(*euler)), "size": vector([2 * radius_m] * 3)}
    sphere["color"] = color(0.1, 0.1, 0.1)
    return entity(t, f"uav{i + 1}", spheres=[sphere])


def line_entity(t: float, entity_id: str, start, end, rgba) -> dict:
    """A line from ``start`` to ``end`` (m, world) of colour ``rgba``, two pixels thick."""
    line = {
        "type": 0,
        "pose": pose((0.0, 0.0, 0.0)),
        "thickness": 2.0,
        "scale_invariant": True,
        "points": [vector(start), vector(end)],
        "color": color(*(float(c) for c in rgba)),
        "colors": [],
        "indices": [],
    }
    return entity(t, entity_id, lines=[line])


def world_entities(t: float, scenario: Scenario, centres, top_m: float, mark_m: float) -> list:
    """The cylinders at ``centres`` ((m, 2) m) standing ``top_m`` tall, the waypoints and the
    target as spheres of diameter ``mark_m``."""
    entities = []
    for j, spec in enumerate(scenario.obstacles):
        centre = (*centres[j], 0.5 * top_m)
        size = vector((2 * spec.radius, 2 * spec.radius, top_m))
        cylinder = {"pose": pose(centre), "size": size, "color": color(0.5, 0.5, 0.5, 0.6)}
        entities.append(entity(t, f"obstacle{j + 1}", cylinders=[cylinder]))
    marks = [*scenario.waypoints, scenario.goal]
    for w, point in enumerate(marks):
        colour = color(0.9, 0.1, 0.2) if w == len(marks) - 1 else color(0.2, 0.7, 0.2)
        mark = {"pose": pose(point), "size": vector([mark_m] * 3), "color": colour}
        name = "target" if w == len(marks) - 1 else f"waypoint{w + 1}"
        entities.append(entity(t, name, spheres=[mark]))
    return entities


def scene_top_m(altitudes_m) -> float:
    """How tall the cylinders are drawn: 1.5 times the highest altitude, 1.5 m at least."""
    return 1.5 * max(float(np.max(altitudes_m)), 1.0)


def scene_update(log: RunLog, scenario: Scenario, k: int, tension_max_N: float) -> dict:
    """The ``foxglove.SceneUpdate`` of logged sample k."""
    t = float(log.time[k])
    bodies = scenario.airframe_array("body_radius")
    body = float(bodies.mean())  # the size of the marks
    gamma = np.linalg.norm(log.tension[k], axis=1)
    entities = []
    for i in range(log.uav_pos.shape[1]):
        entities.append(uav_entity(t, i, log.uav_pos[k, i], log.euler[k, i], bodies[i]))
        if not log.cable_cut[k, i]:
            rgba = tension_rgba(gamma[i], tension_max_N)
            end = log.cable_anchor[k, i]
            entities.append(line_entity(t, f"cable{i + 1}", log.uav_pos[k, i], end, rgba))
    if scenario.payload.model == "rigid":  # the box at its attitude
        cube = {"pose": pose(log.payload_pos[k], log.payload_quat[k])}
        cube["size"] = vector(scenario.payload.size)
    else:
        cube = {"pose": pose(log.payload_pos[k]), "size": vector([max(body, 0.05)] * 3)}
    cube["color"] = color(0.9, 0.6, 0.1)
    entities.append(entity(t, "payload", cubes=[cube]))
    top = scene_top_m(log.uav_pos[:, :, 2])
    entities += world_entities(t, scenario, log.obstacle_center[k], top, 2 * body)
    return {"deletions": [], "entities": entities}


class McapChannels:
    """An MCAP file of JSON channels, each with its JSON Schema (``schemas``: topic to schema,
    titled with the schema's name): :meth:`put` writes one message, :meth:`finish` closes it.
    Times are seconds from the recording's start, written in nanoseconds."""

    def __init__(self, stream, schemas: dict[str, dict]) -> None:
        self.writer = Writer(stream)
        self.writer.start(profile="", library="tetherlift")
        self.channels = {}
        for topic, schema in schemas.items():
            data = json.dumps(schema).encode()
            sid = self.writer.register_schema(schema["title"], "jsonschema", data)
            self.channels[topic] = self.writer.register_channel(topic, "json", sid)

    def put(self, topic: str, t_s: float, message: dict) -> None:
        ns = round(float(t_s) * NS)
        data = json.dumps(message, separators=(",", ":")).encode()
        self.writer.add_message(self.channels[topic], log_time=ns, data=data, publish_time=ns)

    def finish(self) -> None:
        self.writer.finish()


def write_mcap(path: Path, log: RunLog, scenario: Scenario) -> Path:
    """Write ``path`` (see the module docstring); returns it."""
    gamma = np.linalg.norm(log.tension, axis=2)
    gamma_est = np.linalg.norm(log.tension_est, axis=2)
    tension_max = max(float(gamma.max()), 1e-9)
    swing = payload_swing_deg(log)
    contacts = contacts_per_sample(system_clearances(log, scenario))
    with open(path, "wb") as stream:
        mcap = McapChannels(
            stream, {"/scene": SCENE_SCHEMA, "/uavs": UAVS_SCHEMA, "/system": SYSTEM_SCHEMA}
        )
        put = mcap.put
        for k in scene_rows(log.time):
            put("/scene", float(log.time[k]), scene_update(log, scenario, int(k), tension_max))
        for k, t in enumerate(log.time):
            uavs = [
                {
                    "uav": i + 1,
                    "position_m": vector(log.uav_pos[k, i]),
                    "velocity_m_s": vector(log.uav_vel[k, i]),
                    "reference_m": vector(log.ref_pos[k, i]),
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
                "payload_m": vector(log.payload_pos[k]),
                "payload_swing_deg": float(swing[k]),
                "tension_spread": float(tension_spread(gamma[k])),
                "J1_est_N2": float(log.cost[k, CostTerm.J1_EST]),
                "J2_m2_s": float(log.cost[k, CostTerm.J2]),
                "contacts": {kind: int(contacts[kind][k]) for kind in KINDS},
                "tensions_N": [float(g) for g in gamma[k]],
            }
            put("/system", float(t), system)
        mcap.finish()
    return path

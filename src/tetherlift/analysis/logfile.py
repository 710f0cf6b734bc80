"""The run log as a Parquet table: one row per logged sample, one column per quantity.

Columns (SI units, world frame): ``time_s``; per UAV i, ``uav{i}_{x,y,z}`` (true position),
``uav{i}_v{x,y,z}``, ``ref{i}_{x,y,z}`` (desired position), ``ref{i}_v{x,y,z}``,
``uav{i}_{roll,pitch,yaw}`` and ``uav{i}_{roll,pitch,yaw}_d`` (desired), ``tension{i}_{x,y,z}``
(true) and ``tension_est{i}_{x,y,z}`` (the observer's), ``tension{i}_N`` and
``tension_est{i}_N`` (magnitudes), ``thrust{i}_N``, ``taut{i}``; ``payload_{x,y,z}``,
``payload_v{x,y,z}`` and ``payload_swing_deg`` (about the formation's centroid); per
obstacle k, ``obstacle{k}_{x,y}``; ``J1_est``, ``J2``, ``J_est`` (the planner's costs) and
J2's parts ``J2_spacing``, ``J2_obstacles``, ``J2_target``;
``J1_true`` (J1 of the true tensions) and ``planning``; per contact kind (see
:mod:`tetherlift.analysis.contacts`), ``contacts_{kind}`` (pairs in contact) and
``clearance_{kind}_m`` (the least clearance, negative when intersecting; NaN with no pair).
Metadata: the scenario as YAML.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import yaml

from tetherlift.analysis.contacts import KINDS, system_clearances
from tetherlift.analysis.metrics import payload_swing_deg
from tetherlift.runlog import RunLog
from tetherlift.scenarios.config import Scenario

XYZ = ("x", "y", "z")
EULER = ("roll", "pitch", "yaw")


def log_columns(log: RunLog, scenario: Scenario) -> dict[str, np.ndarray]:
    """The log flattened into named columns (see the module docstring)."""
    cols: dict[str, np.ndarray] = {"time_s": log.time}
    n = log.uav_pos.shape[1]
    for i in range(n):
        for prefix, array, names in (
            (f"uav{i}_", log.uav_pos, XYZ),
            (f"uav{i}_v", log.uav_vel, XYZ),
            (f"ref{i}_", log.ref_pos, XYZ),
            (f"ref{i}_v", log.ref_vel, XYZ),
            (f"uav{i}_", log.euler, EULER),
            (f"tension{i}_", log.tension, XYZ),
            (f"tension_est{i}_", log.tension_est, XYZ),
        ):
            for c, name in enumerate(names):
                cols[f"{prefix}{name}"] = array[:, i, c]
        for c, name in enumerate(EULER):
            cols[f"uav{i}_{name}_d"] = log.euler_d[:, i, c]
        cols[f"tension{i}_N"] = np.linalg.norm(log.tension[:, i], axis=1)
        cols[f"tension_est{i}_N"] = np.linalg.norm(log.tension_est[:, i], axis=1)
        cols[f"thrust{i}_N"] = log.thrust[:, i]
        cols[f"taut{i}"] = log.taut[:, i]
    for c, name in enumerate(XYZ):
        cols[f"payload_{name}"] = log.payload_pos[:, c]
    for c, name in enumerate(XYZ):
        cols[f"payload_v{name}"] = log.payload_vel[:, c]
    cols["payload_swing_deg"] = payload_swing_deg(log)
    for k in range(log.obstacle_center.shape[1]):
        cols[f"obstacle{k}_x"] = log.obstacle_center[:, k, 0]
        cols[f"obstacle{k}_y"] = log.obstacle_center[:, k, 1]
    gamma = np.linalg.norm(log.tension, axis=2)
    cols["J1_est"] = log.cost[:, 0]
    cols["J2"] = log.cost[:, 1]
    cols["J2_spacing"] = log.cost[:, 2]
    cols["J2_obstacles"] = log.cost[:, 3]
    cols["J2_target"] = log.cost[:, 4]
    cols["J_est"] = log.cost[:, 0] + log.cost[:, 1]
    cols["J1_true"] = np.sum((gamma - gamma.mean(axis=1, keepdims=True)) ** 2, axis=1)
    cols["planning"] = log.planning
    clearances = system_clearances(log, scenario)
    for kind in KINDS:
        flat = clearances[kind].reshape(len(log.time), -1)
        cols[f"contacts_{kind}"] = np.sum(flat < 0.0, axis=1)
        cols[f"clearance_{kind}_m"] = (
            flat.min(axis=1) if flat.shape[1] else np.full(len(log.time), np.nan)
        )
    return cols


def write_log(path: Path, log: RunLog, scenario: Scenario) -> None:
    """Write the log to ``path`` as Parquet, with the scenario in the file's metadata."""
    table = pa.table(log_columns(log, scenario))
    meta = {b"tetherlift.scenario": yaml.safe_dump(scenario.model_dump(mode="json")).encode()}
    pq.write_table(table.replace_schema_metadata(meta), path, compression="zstd")


def read_log(path: Path) -> pa.Table:
    """Read a log written by :func:`write_log`."""
    return pq.read_table(path)

"""The run log on disk: three tidy Parquet tables with the unit of every column in its schema.

* ``log.parquet``, one row per logged sample: the system as a whole (the payload, the
  planner's costs, the contacts of each kind and their least clearance);
* ``log_uavs.parquet``, one row per sample and UAV (the long, "tidy" form: a 200-UAV team
  gives 200 rows per sample, not 5,000 columns), UAV by UAV;
* ``log_obstacles.parquet``, one row per sample and cylinder, as the team observed it.

The three share the key ``sample`` (0, 1, ... in time order) and ``time`` (s). UAVs and
cylinders are numbered from 1 (``uav``, ``obstacle``), as in the figures, the messages and
the replay. Every field carries ``unit`` (SI, world frame; ``1`` for a count or a flag) and
``description`` in its Arrow metadata; the schema's metadata holds the scenario (YAML), the
package version and ``tetherlift.index_base = 1``. Per-UAV and per-cylinder quantities are
stored as float32 rounded to MANTISSA_BITS bits (a relative step of 2e-6, about six
significant digits: 0.2 mm at 100 m), the system's as float64; the in-memory
:class:`~tetherlift.runlog.RunLog` (float64) is what the metrics are computed on. A 200-UAV,
90 s mission logged at 100 Hz takes about 30 MB.

:func:`export_csv` writes the same tables as CSV, the unit in each header (``x [m]``).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq
import yaml

from tetherlift.analysis.contacts import KINDS, contacts_per_sample, system_clearances
from tetherlift.analysis.metrics import payload_swing_deg, payload_tilt_deg
from tetherlift.contracts import PLANNER_COST_TERMS
from tetherlift.measures import tension_j1
from tetherlift.outputs import atomic_path
from tetherlift.runlog import RunLog
from tetherlift.scenarios.config import Scenario

TABLES = ("log", "log_uavs", "log_obstacles")
MANTISSA_BITS = 18  # of float32's 23, kept in the per-UAV and per-cylinder tables
XYZ = ("x", "y", "z")
EULER = ("roll", "pitch", "yaw")


class Column(NamedTuple):
    """One column: its name, unit, description and values (one per row of its table)."""

    name: str
    unit: str
    description: str
    values: np.ndarray


def entity_columns(
    array: np.ndarray, names: tuple[str, ...], affix: str, unit: str, what: str
) -> list[Column]:
    """Columns of a (K, e, c) array in the long form, entity by entity (row j * K + k), one
    per component, named ``{prefix}{component}{suffix}`` for ``affix = "prefix*suffix"``."""
    prefix, _, suffix = affix.partition("*")
    return [
        Column(f"{prefix}{name}{suffix}", unit, f"{what}, {name}", long_values(array[..., c]))
        for c, name in enumerate(names)
    ]


def long_values(array: np.ndarray) -> np.ndarray:
    """A (K, e) array as one column, entity by entity."""
    return np.ascontiguousarray(array.reshape(array.shape[0], -1).T).reshape(-1)


def key_columns(time: np.ndarray, entities: int, entity: str) -> list[Column]:
    """The key columns of a long table: ``sample``, ``time`` and the entity's number."""
    samples = len(time)
    sample = np.tile(np.arange(samples, dtype=np.int32), entities)
    columns = [
        Column("sample", "1", "the logged sample, from 0 in time order", sample),
        Column("time", "s", "simulated time", np.tile(time, entities)),
    ]
    if entity:
        number = np.repeat(np.arange(1, entities + 1, dtype=np.int32), samples)
        columns.append(Column(entity, "1", f"the {entity}'s number, from 1", number))
    return columns


def uav_columns(log: RunLog) -> list[Column]:
    """The columns of ``log_uavs.parquet`` (see the module docstring)."""
    n = log.uav_pos.shape[1]
    return [
        *key_columns(log.time, n, "uav"),
        *entity_columns(log.uav_pos, XYZ, "*", "m", "true position"),
        *entity_columns(log.uav_vel, XYZ, "*_vel", "m/s", "true velocity"),
        *entity_columns(log.pos_est, XYZ, "*_est", "m", "the team's estimated position"),
        Column(
            "fix_age",
            "s",
            "since the state estimator last accepted a frame (to the millisecond)",
            long_values(np.round(log.fix_age, 3)),  # whole control steps: a few values, well packed
        ),
        Column(
            "frames_rejected",
            "1",
            "motion-capture frames the state estimator's gate rejected so far",
            long_values(log.frames_rejected),
        ),
        Column(
            "loss_cause",
            "1",
            "why the team called the UAV lost: 0 it has not, 1 its cable stopped carrying, "
            "2 it stopped following its commands",
            long_values(log.loss_cause),
        ),
        *entity_columns(log.ref_pos, XYZ, "*_ref", "m", "desired position"),
        *entity_columns(log.ref_vel, XYZ, "*_vel_ref", "m/s", "desired velocity"),
        *entity_columns(log.euler, EULER, "*", "rad", "true attitude (ZYX Euler)"),
        *entity_columns(log.euler_d, EULER, "*_ref", "rad", "desired attitude (ZYX Euler)"),
        *entity_columns(log.tension, XYZ, "tension_*", "N", "true cable tension, payload to UAV"),
        *entity_columns(
            log.cable_anchor, XYZ, "anchor_*", "m", "where the cable holds the payload"
        ),
        *entity_columns(log.tension_est, XYZ, "tension_est_*", "N", "the controller's estimate"),
        Column("thrust", "N", "commanded collective thrust", long_values(log.thrust)),
        *entity_columns(log.torque, XYZ, "torque_*", "N m", "commanded torque, body frame"),
        Column("taut", "1", "the cable is taut", long_values(log.taut)),
        Column(
            "cable_cut", "1", "the cable has snapped or been released", long_values(log.cable_cut)
        ),
    ]


def obstacle_columns(log: RunLog, scenario: Scenario) -> list[Column]:
    """The columns of ``log_obstacles.parquet``: each cylinder's observed centre and radius."""
    m = log.obstacle_center.shape[1]
    radius = np.array([o.radius for o in scenario.obstacles], dtype=float)
    return [
        *key_columns(log.time, m, "obstacle"),
        *entity_columns(log.obstacle_center, XYZ[:2], "*", "m", "observed centre"),
        Column("radius", "m", "cylinder radius", np.repeat(radius, len(log.time))),
    ]


def system_columns(log: RunLog, scenario: Scenario) -> list[Column]:
    """The columns of ``log.parquet``: one row per sample."""
    gamma = np.linalg.norm(log.tension, axis=2)
    cols = [
        *key_columns(log.time, 1, ""),
        *entity_columns(log.payload_pos[:, None], XYZ, "payload_*", "m", "payload true position"),
        *entity_columns(log.payload_vel[:, None], XYZ, "payload_*_vel", "m/s", "payload velocity"),
        *entity_columns(
            log.payload_est[:, None], XYZ, "payload_*_est", "m", "the planner's estimate"
        ),
        Column(
            "payload_swing", "deg", "off the centroid's downward vertical", payload_swing_deg(log)
        ),
        *entity_columns(
            log.payload_quat[:, None],
            ("w", "x", "y", "z"),
            "payload_q*",
            "1",
            "payload attitude (rigid body), body to world quaternion",
        ),
        *entity_columns(
            log.payload_omega[:, None],
            XYZ,
            "payload_rate_*",
            "rad/s",
            "payload body rates (rigid body)",
        ),
        Column(
            "payload_tilt",
            "deg",
            "payload body z axis off the vertical (rigid body)",
            payload_tilt_deg(log),
        ),
        Column("J1_true", "N^2", "J1 of the true tensions", tension_j1(gamma)),
        Column("planning", "1", "the planner was in charge", log.planning),
        Column("route_index", "1", "the waypoint flown to (from 0)", log.route_index),
        Column("stalls", "1", "stalls noticed so far", log.stalls),
    ]
    units = {"J1_est": "N^2"}
    for k, term in enumerate(PLANNER_COST_TERMS):
        unit = units.get(term, "m^2/s")
        cols.append(Column(term, unit, f"the planner's cost term {term}", log.cost[:, k]))
    clearances = system_clearances(log, scenario)
    in_contact = contacts_per_sample(clearances)
    for kind in KINDS:
        flat = clearances[kind].reshape(len(log.time), -1)
        cols.append(Column(f"contacts_{kind}", "1", f"pairs in contact ({kind})", in_contact[kind]))
        least = flat.min(axis=1) if flat.shape[1] else np.full(len(log.time), np.nan)
        cols.append(Column(f"clearance_{kind}", "m", f"least clearance ({kind})", least))
    return cols


def rounded_float32(values: np.ndarray) -> np.ndarray:
    """``values`` as float32 rounded to MANTISSA_BITS bits (to nearest): a relative step of
    2^-(MANTISSA_BITS+1), 0.2 mm at 100 m. The low bits of a float32 are noise to a
    compressor; without them a 200-UAV log is half the size."""
    bits = np.asarray(values, dtype=np.float32).view(np.uint32)
    drop = 23 - MANTISSA_BITS
    kept = (bits + np.uint32(1 << (drop - 1))) & np.uint32((0xFFFFFFFF >> drop) << drop)
    finite = np.isfinite(values)  # rounding must not turn the largest floats into inf or nan
    return np.where(finite, kept.view(np.float32), np.float32(values))


def arrow_table(columns: list[Column], rounded: bool, meta: dict[bytes, bytes]) -> pa.Table:
    """The columns as an Arrow table, each field's unit and description in its metadata
    (``rounded``: floats but ``time`` as :func:`rounded_float32`)."""
    arrays, schema = [], []
    for col in columns:
        values = col.values
        if rounded and values.dtype.kind == "f" and col.name != "time":
            values = rounded_float32(values)
        array = pa.array(values)
        arrays.append(array)
        field_meta = {b"unit": col.unit.encode(), b"description": col.description.encode()}
        schema.append(pa.field(col.name, array.type, metadata=field_meta))
    return pa.Table.from_arrays(arrays, schema=pa.schema(schema, metadata=meta))


def table_metadata(scenario: Scenario) -> dict[bytes, bytes]:
    """A log table's schema metadata: the scenario (YAML), the package version, the base of
    the UAVs' and cylinders' numbers."""
    from tetherlift import __version__

    return {
        b"tetherlift.scenario": yaml.safe_dump(scenario.model_dump(mode="json")).encode(),
        b"tetherlift.version": __version__.encode(),
        b"tetherlift.index_base": b"1",
    }


def log_tables(log: RunLog, scenario: Scenario) -> dict[str, pa.Table]:
    """The three tables of the module docstring, keyed by file stem."""
    meta = table_metadata(scenario)
    builders: dict[str, tuple[Callable[[], list[Column]], bool]] = {
        "log": (lambda: system_columns(log, scenario), False),
        "log_uavs": (lambda: uav_columns(log), True),
        "log_obstacles": (lambda: obstacle_columns(log, scenario), True),
    }
    return {
        name: arrow_table(build(), rounded, meta) for name, (build, rounded) in builders.items()
    }


def write_log(out_dir: Path, log: RunLog, scenario: Scenario) -> list[Path]:
    """Write the three tables into ``out_dir`` (:func:`write_table`); returns their paths."""
    paths = []
    for name, table in log_tables(log, scenario).items():
        paths.append(out_dir / f"{name}.parquet")
        write_table(paths[-1], table)
    return paths


def write_table(path: Path, table: pa.Table) -> None:
    """One table into ``path``, atomically (zstd; floats byte-stream split, integers delta
    coded: each entity's series is smooth)."""
    encoding = {
        f.name: "BYTE_STREAM_SPLIT" if pa.types.is_floating(f.type) else "DELTA_BINARY_PACKED"
        for f in table.schema
        if pa.types.is_floating(f.type) or pa.types.is_integer(f.type)
    }
    with atomic_path(path) as temporary:
        pq.write_table(
            table,
            temporary,
            compression="zstd",
            compression_level=6,
            use_dictionary=False,
            column_encoding=encoding,
        )


def read_log(out_dir: Path) -> dict[str, pa.Table]:
    """The tables written by :func:`write_log`, keyed by file stem."""
    return {name: pq.read_table(Path(out_dir) / f"{name}.parquet") for name in TABLES}


def unit(table: pa.Table, column: str) -> str:
    """The unit of a column of a table read back."""
    return table.schema.field(column).metadata[b"unit"].decode()


def export_csv(out_dir: Path) -> list[Path]:
    """Write each Parquet table of a run as CSV beside it, each header ``name [unit]``."""
    paths = []
    for name, table in read_log(out_dir).items():
        headers = [f"{f.name} [{unit(table, f.name)}]" for f in table.schema]
        path = Path(out_dir) / f"{name}.csv"
        pacsv.write_csv(table.rename_columns(headers), path)
        paths.append(path)
    return paths

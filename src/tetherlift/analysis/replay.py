"""A 3D replay of a run as a Rerun recording (``replay.rrd``; the ``viz`` extra).

Entities (world frame, z up, metres; UAVs, cables and cylinders numbered from 1):

* ``world/uav{i}``: a transform (position and attitude) with a flat box of the body's size,
  so roll and pitch show;
* ``world/cables``: one segment per cable from its UAV to the payload, coloured by its
  tension (blue slack, red at the run's highest tension; a cut cable is not drawn);
* ``world/payload`` (a point) and ``world/payload_trail`` (its whole path, a line);
* ``world/obstacles``: the cylinders where the team observed them (as tall as 1.5 times the
  highest UAV altitude);
* ``world/target`` and ``world/waypoints``;
* ``plots/tension/cable{i}`` (true) and ``plots/tension_est/cable{i}`` for up to ten cables,
  ``plots/tension/{min,median,max}`` past that; ``plots/spread``, ``plots/J1`` [N^2],
  ``plots/J2`` [m^2/s], ``plots/swing_deg`` and ``plots/contacts``.

Everything is on the ``time`` timeline (simulated seconds). The 3D entities are written at
most ``SCENE_HZ`` times per second, the plots at every logged sample. Columns are sent whole
(``rerun.send_columns``): a 90 s run of 200 UAVs writes in seconds.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tetherlift.analysis.contacts import contacts_per_sample, system_clearances
from tetherlift.analysis.metrics import payload_swing_deg
from tetherlift.analysis.scene import scene_rows, tension_rgba
from tetherlift.contracts import CostTerm
from tetherlift.errors import ConfigError
from tetherlift.measures import tension_spread
from tetherlift.rotations import quat_from_euler
from tetherlift.runlog import RunLog
from tetherlift.scenarios.config import Scenario

MAX_CABLE_SERIES = 10  # one plot per cable up to this many, then the team's percentiles


def require_rerun():
    """The ``rerun`` module, or a ConfigError that says how to install it."""
    try:
        import rerun
    except ImportError:
        raise ConfigError(
            "--rerun: the 3D replay needs the viz extra: pip install 'tetherlift[viz]'"
        ) from None
    return rerun


def _scalars(rr, rec, path: str, seconds, values: np.ndarray) -> None:
    rr.send_columns(
        path,
        indexes=[rr.TimeColumn("time", duration=seconds)],
        columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)),
        recording=rec,
    )


def write_replay(path: Path, log: RunLog, scenario: Scenario) -> Path:
    """Write the recording of the module docstring to ``path``; returns it."""
    rr = require_rerun()
    rec = rr.RecordingStream("tetherlift", recording_id=scenario.name)
    rec.save(str(path), default_blueprint=_blueprint())
    rows = scene_rows(log.time)
    t = log.time[rows]
    time_column = [rr.TimeColumn("time", duration=t)]
    n = log.uav_pos.shape[1]
    bodies = scenario.airframe_array("body_radius")
    body = float(bodies.mean())  # the size of the marks
    gamma = np.linalg.norm(log.tension, axis=2)
    highest = float(gamma.max())

    rr.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True, recording=rec)
    for i in range(n):
        entity = f"world/uav{i + 1}"
        quats = np.array([quat_from_euler(*e) for e in log.euler[rows, i]])  # (w, x, y, z)
        rr.log(
            entity,
            rr.Boxes3D(half_sizes=[bodies[i], bodies[i], 0.2 * bodies[i]], colors=[40, 40, 40]),
            static=True,
            recording=rec,
        )
        rr.send_columns(
            entity,
            indexes=time_column,
            columns=rr.Transform3D.columns(
                translation=log.uav_pos[rows, i], quaternion=quats[:, [1, 2, 3, 0]]
            ),
            recording=rec,
        )
    # cables: n segments per frame, a cut cable left out (each frame its own length)
    strips, colours, lengths = [], [], []
    for k in rows:
        live = np.flatnonzero(~log.cable_cut[k])
        strips += [np.stack([log.uav_pos[k, i], log.cable_anchor[k, i]]) for i in live]
        colours.append((255 * tension_rgba(gamma[k, live], highest)).round().astype(np.uint8))
        lengths.append(len(live))
    rr.send_columns(
        "world/cables",
        indexes=time_column,
        columns=rr.LineStrips3D.columns(
            strips=strips, colors=np.concatenate(colours).reshape(-1, 4)
        ).partition(lengths),
        recording=rec,
    )
    if scenario.payload.model == "rigid":  # the box, moved and turned
        rr.send_columns(
            "world/payload",
            indexes=time_column,
            columns=rr.Transform3D.columns(
                translation=log.payload_pos[rows],
                quaternion=log.payload_quat[rows][:, [1, 2, 3, 0]],
            ),
            recording=rec,
        )
        half = 0.5 * np.asarray(scenario.payload.size)
        rr.log(
            "world/payload",
            rr.Boxes3D(half_sizes=[half], colors=[230, 150, 25]),
            static=True,
            recording=rec,
        )
    else:
        rr.send_columns(
            "world/payload",
            indexes=time_column,
            columns=rr.Points3D.columns(positions=log.payload_pos[rows]),
            recording=rec,
        )
        rr.log(
            "world/payload",
            rr.Points3D.from_fields(radii=max(body, 0.05), colors=[230, 150, 25]),
            static=True,
            recording=rec,
        )
    rr.log(
        "world/payload_trail",
        rr.LineStrips3D([log.payload_pos[rows]], colors=[230, 150, 25, 120]),
        static=True,
        recording=rec,
    )
    m = log.obstacle_center.shape[1]
    if m:
        top = 1.5 * max(float(log.uav_pos[:, :, 2].max()), 1.0)
        radius = np.array([o.radius for o in scenario.obstacles])
        centres = np.concatenate(
            [log.obstacle_center[rows], np.full((len(rows), m, 1), 0.5 * top)], axis=2
        )
        rr.log(
            "world/obstacles",
            rr.Cylinders3D(
                lengths=np.full(m, top),
                radii=radius,
                centers=centres[0],
                colors=[128, 128, 128, 150],
            ),
            static=True,
            recording=rec,
        )
        rr.send_columns(
            "world/obstacles",
            indexes=time_column,
            columns=rr.Cylinders3D.columns(centers=centres.reshape(-1, 3)).partition([m] * len(t)),
            recording=rec,
        )
    rr.log(
        "world/target",
        rr.Points3D([scenario.goal], radii=max(body, 0.05), colors=[220, 30, 50]),
        static=True,
        recording=rec,
    )
    if scenario.waypoints:
        rr.log(
            "world/waypoints",
            rr.Points3D(scenario.waypoints, radii=max(body, 0.05), colors=[50, 180, 50]),
            static=True,
            recording=rec,
        )
    _plots(rr, rec, log, scenario, gamma)
    rec.flush()
    rec.disconnect()
    return path


def _blueprint():
    """The layout: the 3D scene on the left, the time series stacked on the right."""
    import rerun.blueprint as rrb

    plots = [
        rrb.TimeSeriesView(origin="plots/tension", name="tension, true [N]"),
        rrb.TimeSeriesView(origin="plots/tension_est", name="tension, estimated [N]"),
        rrb.TimeSeriesView(origin="plots/spread", name="tension spread (max - min) / mean"),
        rrb.TimeSeriesView(origin="plots/J1", name="J1 [N^2]"),
        rrb.TimeSeriesView(origin="plots/J2", name="J2 [m^2/s]"),
        rrb.TimeSeriesView(origin="plots/swing_deg", name="payload swing [deg]"),
        rrb.TimeSeriesView(origin="plots/contacts", name="contacts"),
    ]
    scene = rrb.Spatial3DView(origin="world", name="tethered system")
    return rrb.Blueprint(
        rrb.Horizontal(scene, rrb.Vertical(*plots), column_shares=[3, 2]), collapse_panels=True
    )


def _plots(rr, rec, log: RunLog, scenario: Scenario, gamma: np.ndarray) -> None:
    seconds = log.time
    estimate = np.linalg.norm(log.tension_est, axis=2)
    n = gamma.shape[1]
    if n <= MAX_CABLE_SERIES:
        for i in range(n):
            _scalars(rr, rec, f"plots/tension/cable{i + 1}", seconds, gamma[:, i])
            _scalars(rr, rec, f"plots/tension_est/cable{i + 1}", seconds, estimate[:, i])
    else:
        for name, q in (("min", 0), ("median", 50), ("max", 100)):
            _scalars(rr, rec, f"plots/tension/{name}", seconds, np.percentile(gamma, q, axis=1))
            _scalars(
                rr, rec, f"plots/tension_est/{name}", seconds, np.percentile(estimate, q, axis=1)
            )
    _scalars(rr, rec, "plots/spread", seconds, tension_spread(gamma))
    _scalars(rr, rec, "plots/J1", seconds, log.cost[:, CostTerm.J1_EST])
    _scalars(rr, rec, "plots/J2", seconds, log.cost[:, CostTerm.J2])
    _scalars(rr, rec, "plots/swing_deg", seconds, payload_swing_deg(log))
    contacts = sum(contacts_per_sample(system_clearances(log, scenario)).values())
    _scalars(rr, rec, "plots/contacts", seconds, contacts)


def read_replay(path: Path) -> dict[str, list]:
    """The recording's chunks by entity path (``rerun.chunk.RrdReader``): each a list of
    Arrow record batches, for tests and scripts."""
    rr = require_rerun()
    out: dict[str, list] = {}
    for chunk in rr.chunk.RrdReader(path).stream():
        out.setdefault(chunk.entity_path, []).append(chunk.to_record_batch())
    return out

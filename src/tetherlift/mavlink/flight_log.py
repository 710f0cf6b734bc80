"""What the team saw and asked for in a flight over MAVLink: ``fly_uavs.parquet`` and
``fly_tracks.png``.

One row per setpoint step and vehicle (the long form of the run's ``log_uavs.parquet``, with
the same keys ``sample``, ``time`` and ``uav`` from 1, and a unit and description on every
field): each vehicle's state as it reported it (ENU, Euler ZYX), the reference, the desired
attitude and the thrust (the controller's with attitude setpoints; what the vehicle reported
its own loops asked for with position setpoints), the team's tension estimate (the cable
plus the air), and the normalised thrust. Only the team's side: a flight has no truth to log.

:meth:`FlightLog.figure` draws the flight: the plan view of every vehicle's reported track
and its reference with the cylinders and the target, and the tracking error over time
(one line per vehicle up to ten, then the team's spread).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from tetherlift.analysis.figures import ENVELOPE, MAX_LINES, envelope
from tetherlift.analysis.logfile import (
    EULER,
    XYZ,
    Column,
    arrow_table,
    entity_columns,
    key_columns,
    long_values,
    table_metadata,
    write_table,
)
from tetherlift.cylinders import CylinderTracks


class FlightLog:
    """Samples appended step by step (:meth:`append`), written as one table (:meth:`write`)."""

    FIELDS = ("pos", "vel", "euler", "ref", "euler_d", "tension_est", "thrust", "normalised")

    def __init__(self) -> None:
        self.time: list[float] = []
        self.rows: dict[str, list[np.ndarray]] = {name: [] for name in self.FIELDS}

    def __len__(self) -> int:
        return len(self.time)

    def append(self, time_s: float, obs, ref, tension_est, thrust_n, euler_d, normalised) -> None:
        """One step (copied): the observation and the reference (the loop's buffers), the
        tension estimates (n, 3) N, each vehicle's thrust (n,) N and desired attitude (n, 3)
        rad (the controller's, or what the vehicle reported its own loops asked for), and
        its setpoint's normalised thrust (n,)."""
        self.time.append(float(time_s))
        values = (
            obs.uav_pos,
            obs.uav_vel,
            obs.euler,
            ref.pos,
            euler_d,
            tension_est,
            thrust_n,
            normalised,
        )
        for name, value in zip(self.FIELDS, values, strict=True):
            self.rows[name].append(np.array(value, dtype=float))

    def write(self, path: Path, scenario) -> None:
        """``fly_uavs.parquet`` (or ``path``) of the flight, atomically."""
        time = np.array(self.time)
        a = {name: np.array(rows) for name, rows in self.rows.items()}
        n = a["pos"].shape[1]
        columns = [
            *key_columns(time, n, "uav"),
            *entity_columns(a["pos"], XYZ, "*", "m", "position, as the vehicle reported it"),
            *entity_columns(a["vel"], XYZ, "*_vel", "m/s", "velocity, as reported"),
            *entity_columns(a["euler"], EULER, "*", "rad", "attitude, as reported (ZYX Euler)"),
            *entity_columns(a["ref"], XYZ, "*_ref", "m", "the reference"),
            *entity_columns(a["euler_d"], EULER, "*_d", "rad", "the desired attitude"),
            *entity_columns(
                a["tension_est"], XYZ, "tension_est_*", "N", "the team's tension estimate"
            ),
            Column(
                "thrust",
                "N",
                "the collective thrust (commanded, or reported)",
                long_values(a["thrust"]),
            ),
            Column(
                "thrust_setpoint",
                "1",
                "the setpoint's normalised thrust",
                long_values(a["normalised"]),
            ),
        ]
        write_table(Path(path), arrow_table(columns, False, table_metadata(scenario)))

    def figure(self, scenario) -> Figure:
        """The flight's plan view and tracking error (see the module docstring)."""
        time = np.array(self.time)
        pos, ref = np.array(self.rows["pos"]), np.array(self.rows["ref"])
        n = pos.shape[1]
        fig, (plan, track) = plt.subplots(1, 2, figsize=(12, 5))
        for i in range(n):
            label = "reported track" if i == 0 else None
            plan.plot(pos[:, i, 0], pos[:, i, 1], lw=1.0, color=f"C{i % 10}", label=label)
            label = "reference" if i == 0 else None
            plan.plot(ref[:, i, 0], ref[:, i, 1], lw=0.8, ls="--", color="0.4", label=label)
        start = np.zeros((len(scenario.obstacles), 2))
        CylinderTracks.from_specs(scenario.obstacles).centers(0.0, start)
        for k, o in enumerate(scenario.obstacles):
            circle = plt.Circle(start[k], o.radius, color="0.6", alpha=0.5)
            circle.set_label("cylinder (at the start)" if k == 0 else None)
            plan.add_patch(circle)
        goal = scenario.goal
        plan.plot(goal[0], goal[1], "k*", ms=12, label="target")
        plan.set(xlabel="x [m]", ylabel="y [m]", aspect="equal", title="the flight, plan view")
        plan.legend(loc="best", fontsize=8)
        error = np.linalg.norm(pos - ref, axis=2)  # (K, n) m
        if n <= MAX_LINES:
            for i in range(n):
                track.plot(time, error[:, i], lw=1.0, color=f"C{i % 10}", label=f"UAV {i + 1}")
        else:
            spread = np.percentile(error, ENVELOPE, axis=1)
            envelope(track, time, spread, "C0", "the team")
        track.set(xlabel="time [s]", ylabel="tracking error [m]", title="off the reference")
        track.legend(loc="best", fontsize=8)
        return fig

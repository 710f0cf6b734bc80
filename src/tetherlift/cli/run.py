"""``tetherlift run SCENARIO [--out DIR]``: fly a scenario and write its results.

DIR receives ``metrics.json`` (see :mod:`tetherlift.analysis.metrics`), the log's three
Parquet tables (``log.parquet``, ``log_uavs.parquet``, ``log_obstacles.parquet``; see
:mod:`tetherlift.analysis.logfile`) and the figures of :mod:`tetherlift.analysis.figures`.
``--animate`` adds ``animation.gif`` (:mod:`tetherlift.analysis.animation`), ``--rerun`` the
3D replay ``replay.rrd`` (:mod:`tetherlift.analysis.replay`), ``--mcap`` ``log.mcap`` for
Foxglove (:mod:`tetherlift.analysis.mcap_log`). A diverged run still writes the log and
metrics up to the divergence, then exits 3.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import fields
from pathlib import Path

import numpy as np

from tetherlift.analysis.figures import write_figures
from tetherlift.analysis.logfile import TABLES, write_log
from tetherlift.analysis.metrics import compute_metrics
from tetherlift.errors import ConfigError
from tetherlift.outputs import OutputLock, atomic_path, write_text_atomic
from tetherlift.runlog import RunLog
from tetherlift.scenarios.config import load_scenario
from tetherlift.scenarios.mission import build_loop, fly
from tetherlift.studies.sweep import apply_settings


def _by_kind(counts: dict) -> str:
    return ", ".join(f"{kind} {count}" for kind, count in counts.items())


SUMMARY = (
    ("reached_target", "target reached", "{}"),
    ("arrival_time_s", "arrival time [s]", "{:.1f}"),
    ("min_obstacle_clearance_m", "min obstacle clearance [m]", "{:.3f}"),
    ("min_uav_separation_m", "min UAV separation [m]", "{:.3f}"),
    ("collisions", "collisions (episodes)", "{}"),
    ("collisions_by_kind", "  by kind", _by_kind),
    ("min_cable_clearance_m", "min cable clearance [m]", "{:.3f}"),
    ("min_payload_clearance_m", "min payload clearance [m]", "{:.3f}"),
    ("obstacle_in_polygon_s", "obstacle inside the polygon [s]", "{:.2f}"),
    ("stalls", "stalls (rerouted)", "{}"),
    ("payload_in_hull_fraction", "payload inside the polygon", "{:.1%}"),
    ("tension_spread_initial", "tension spread, initial", "{:.3f}"),
    ("tension_spread_final", "tension spread, final", "{:.4f}"),
    ("J1_initial", "J1 initial [N^2]", "{:.3g}"),
    ("J1_final", "J1 final [N^2]", "{:.3g}"),
    ("tracking_rms_m", "tracking RMS [m]", "{:.4f}"),
    ("estimator_rms_N", "estimator RMS [N]", "{:.4f}"),
    ("max_tension_N", "max tension [N]", "{:.2f}"),
    ("team_endurance_s", "team endurance left [min]", lambda s: f"{s / 60.0:.1f}"),
    ("slack_events", "slack events", "{}"),
    ("wall_time_s", "wall time [s]", "{:.2f}"),
    ("real_time_factor", "real-time factor", "{:.0f}x"),
)


class ProgressBar:
    """The flight's progress on stderr in simulated seconds, drawn by tqdm (as campaigns'
    is): redrawn in place on a terminal, a line every tenth of the flight otherwise."""

    FORMAT = "{desc} |{bar:30}| {n:.1f}/{total:.1f} s simulated [{elapsed}]"

    def __init__(self, label: str) -> None:
        self.label = label
        self.tty = sys.stderr.isatty()
        self.tenths_shown = 0
        self.t0 = time.perf_counter()
        self.bar = None

    def __call__(self, done_s: float, total_s: float) -> None:
        from tqdm import tqdm

        if self.tty:
            if self.bar is None:
                self.bar = tqdm(desc=self.label, total=total_s, bar_format=self.FORMAT)
            self.bar.update(done_s - self.bar.n)
            if done_s >= total_s:
                self.bar.close()
            return
        tenths = int(10 * done_s / total_s + 1e-9)
        if tenths > self.tenths_shown:
            self.tenths_shown = tenths
            elapsed = time.perf_counter() - self.t0
            line = tqdm.format_meter(
                done_s, total_s, elapsed, prefix=self.label, bar_format=self.FORMAT
            )
            sys.stderr.write(line + "\n")
            sys.stderr.flush()


def summary_table(metrics: dict) -> str:
    """The headline metrics as an aligned two-column table."""
    rows = []
    for key, label, fmt in SUMMARY:
        value = metrics.get(key)
        if value is None:
            rows.append((label, "-"))
        else:
            rows.append((label, fmt(value) if callable(fmt) else fmt.format(value)))
    width = max(len(label) for label, _ in rows)
    return "\n".join(f"  {label:<{width}}  {value}" for label, value in rows)


def check_writable(out: Path, names: list[str]) -> None:
    """Refuse, before anything flies, an output folder that cannot take ``names``."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".tetherlift-write-probe"
        probe.touch()
        probe.unlink()
    except OSError as err:
        raise ConfigError(f"--out: cannot write into {str(out)!r}: {err.strerror}") from None
    for name in names:
        if (out / name).is_dir():
            raise ConfigError(f"--out: {str(out / name)!r} is a directory; cannot write {name}")


def _finite_rows(log: RunLog) -> RunLog:
    """The log up to its last row whose states are all finite (what the figures can draw)."""
    finite = np.isfinite(log.uav_pos).all(axis=(1, 2)) & np.isfinite(log.payload_pos).all(axis=1)
    finite &= np.isfinite(log.tension).all(axis=(1, 2))
    keep = len(finite) if finite.all() else int(np.argmin(finite))
    return RunLog(**{f.name: getattr(log, f.name)[:keep] for f in fields(RunLog)})


def run(
    scenario_ref: str,
    out_dir: str | None,
    figures: bool = True,
    animate: bool = False,
    settings: list[str] = (),
    rerun: bool = False,
    mcap: bool = False,
) -> int:
    """Fly ``scenario_ref`` (a file or a built-in name), its fields overridden by
    ``settings`` (``FIELD=VALUE``), and write into ``out_dir`` (default ``results/<name>``).
    Returns the exit code (0 or 3)."""
    scenario = load_scenario(scenario_ref)
    if settings:
        scenario = apply_settings(scenario, list(settings))
    out = Path(out_dir) if out_dir else Path("results") / scenario.name
    loop = build_loop(scenario)
    if rerun:
        from tetherlift.analysis.replay import require_rerun

        require_rerun()  # before anything flies
    with OutputLock(out):  # one run writes into a folder at a time
        check_writable(out, ["metrics.json", *(f"{t}.parquet" for t in TABLES)])
        return _fly_and_write(scenario, loop, out, figures, animate, rerun, mcap)


def _fly_and_write(scenario, loop, out: Path, figures, animate, rerun, mcap) -> int:
    """Fly ``loop`` and write every result into ``out`` (each file atomically)."""
    for notice in loop.notices:
        print(f"note: {notice}")
    flight = fly(scenario, loop, progress=ProgressBar(scenario.name))
    if len(flight.log.time) == 0:
        metrics = {"scenario": scenario.name, "completed": False}
    else:
        metrics = compute_metrics(
            flight.log,
            scenario,
            flight.wall_time_s,
            flight.waypoints,
            flight.loop.controller.margins,
        )
        metrics["completed"] = flight.diverged is None
        metrics["compile_time_s"] = flight.compile_time_s
        metrics["notices"] = list(loop.notices)  # the set-up's repairs and pre-flight warnings
        write_log(out, flight.log, scenario)
    if flight.diverged is not None:
        metrics["diverged"] = str(flight.diverged)
    write_text_atomic(out / "metrics.json", json.dumps(metrics, indent=2) + "\n")
    drawn = _finite_rows(flight.log)
    if figures and len(drawn.time) > 1:
        write_figures(drawn, scenario, out)
    made = ["metrics.json", "log*.parquet"] + (["figures"] if figures else [])
    extras = []
    if animate:
        from tetherlift.analysis.animation import write_animation

        extras.append(("animation.gif", write_animation))
    if rerun:
        from tetherlift.analysis.replay import write_replay

        extras.append(("replay.rrd", lambda log, sc, path: write_replay(path, log, sc)))
    if mcap:
        from tetherlift.analysis.mcap_log import write_mcap

        extras.append(("log.mcap", lambda log, sc, path: write_mcap(path, log, sc)))
    for name, write in extras if len(drawn.time) > 1 else ():
        with atomic_path(out / name) as temporary:
            write(drawn, scenario, temporary)
        made.append(name)
    print(
        f"{scenario.name}: {flight.simulated_s:.1f} s simulated in {flight.wall_time_s:.2f} s "
        f"(compiling or loading the compiled loop took {flight.compile_time_s:.1f} s before)"
    )
    if len(flight.log.time):
        print(summary_table(metrics))
    print(f"results in {out}/ ({', '.join(made)})")
    if flight.diverged is not None:
        print(f"tetherlift: {flight.diverged} (partial results written)", file=sys.stderr)
        return 3
    return 0

"""``tetherlift sweep SCENARIO --set FIELD=V1,V2 ... [--out DIR] [--jobs N]``.

Writes ``sweep.json`` and ``sweep.csv`` (one row per point: the values set, then the metrics
of :mod:`tetherlift.analysis.metrics`) and prints a short table. Exit 0 when every point
completed, 3 when one diverged (its row says where; every row is still written).
"""

from __future__ import annotations

import csv
import json
import time
from pathlib import Path

from tetherlift.errors import ConfigError
from tetherlift.outputs import OutputLock, atomic_path, write_text_atomic
from tetherlift.scenarios.config import load_scenario
from tetherlift.studies.sweep import parse_axis, run_sweep

SHOWN = (
    "reached_target",
    "arrival_time_s",
    "min_obstacle_clearance_m",
    "tension_spread_final",
    "estimator_rms_N",
)


def _cell(value) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return "-" if value is None else str(value)


def run(scenario_ref: str, settings: list[str], out_dir: str | None, jobs: int) -> int:
    """Run the sweep and write its table. Returns the exit code (0 or 3)."""
    if not settings:
        raise ConfigError("--set: give at least one FIELD=VALUE[,VALUE...]")
    if jobs < 1:
        raise ConfigError(f"--jobs: must be >= 1, got {jobs}")
    base = load_scenario(scenario_ref)
    axes = [parse_axis(text) for text in settings]
    out = Path(out_dir) if out_dir else Path("results") / f"{base.name}-sweep"
    with OutputLock(out):
        t0 = time.perf_counter()
        rows = run_sweep(base, axes, jobs)
        wall = time.perf_counter() - t0
        write_text_atomic(out / "sweep.json", json.dumps(rows, indent=2) + "\n")
        columns = list(dict.fromkeys(key for row in rows for key in row))
        with atomic_path(out / "sweep.csv") as temporary, temporary.open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=columns)
            writer.writeheader()
            writer.writerows(rows)
    keys = [path for path, _ in axes] + [k for k in SHOWN if k in columns]
    table = [keys] + [[_cell(row.get(k)) for k in keys] for row in rows]
    widths = [max(len(r[c]) for r in table) for c in range(len(keys))]
    for r in table:
        print("  ".join(cell.rjust(w) for cell, w in zip(r, widths, strict=True)))
    print(f"{len(rows)} points in {wall:.1f} s; results in {out}/ (sweep.json, sweep.csv)")
    return 0 if all(row.get("completed") for row in rows) else 3

"""``tetherlift export DIR --csv``: a run's log tables as CSV beside the Parquet ones."""

from __future__ import annotations

from pathlib import Path

from tetherlift.analysis.logfile import TABLES, export_csv
from tetherlift.errors import ConfigError


def run(run_dir: str, csv: bool) -> int:
    """Write the CSV files; returns the exit code."""
    if not csv:
        raise ConfigError("export: name a format (--csv)")
    missing = [t for t in TABLES if not (Path(run_dir) / f"{t}.parquet").is_file()]
    if missing:
        raise ConfigError(
            f"export: {run_dir!r} has no {missing[0]}.parquet (is it a run's folder?)"
        )
    for path in export_csv(Path(run_dir)):
        print(f"wrote {path}")
    return 0

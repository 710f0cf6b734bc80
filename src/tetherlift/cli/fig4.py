"""``tetherlift fig4 [--out DIR] [--jobs N]``: the split study of
:mod:`tetherlift.studies.split_study`, printed as a table and written as
``fig4_split.csv`` and ``fig4_split.png``."""

from __future__ import annotations

from pathlib import Path

from tetherlift.errors import ConfigError
from tetherlift.studies.split_study import split_study, write_split_study


def run(out_dir: str, jobs: int) -> int:
    """Fly the study and write it. Returns the exit code (0)."""
    if jobs < 1:
        raise ConfigError(f"--jobs: must be >= 1, got {jobs}")
    rows = split_study(jobs=jobs)
    paths = write_split_study(rows, Path(out_dir))
    print(f"{'team term':<17} {'c':>6}  {'split':>6}  {'contact':>7}  {'reached':>7}  runs")
    for r in rows:
        print(
            f"{r['team_term']:<17} {r['c']:>6g}  {r['split_share']:>6.0%}  "
            f"{r['collision_share']:>7.0%}  {r['reached_share']:>7.0%}  {r['runs']}"
        )
    print(f"results in {', '.join(str(p) for p in paths)}")
    return 0

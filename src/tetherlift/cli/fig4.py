"""``tetherlift fig4 [--out DIR] [--jobs N]``: the split study of
:mod:`tetherlift.studies.split_study` (against c and against the team term's range), printed
as a table and written as ``fig4_split.csv`` and ``fig4_split.png``."""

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
    print(
        f"{'sweep':<6} {'team term':<17} {'c':>5} {'range m':>8} {'/reach':>6}  {'split':>5}  "
        f"{'inside s':>8}  {'contact':>7}  {'reached':>7}  runs"
    )
    for r in rows:
        print(
            f"{r['sweep']:<6} {r['team_term']:<17} {r['c']:>5g} {r['team_range_m']:>8.2f} "
            f"{r['range_over_reach']:>6.2f}  {r['split_share']:>5.0%}  "
            f"{r['mean_obstacle_in_polygon_s']:>8.2f}  {r['collision_share']:>7.0%}  "
            f"{r['reached_share']:>7.0%}  {r['runs']}"
        )
    print(f"results in {', '.join(str(p) for p in paths)}")
    return 0

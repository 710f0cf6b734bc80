"""``tetherlift experiment``: the paper's lab transport (29.5 s) against the built-in
``paper-experiment-3uav`` at its default cruise speed and at the cruise speed that flies the
paper's timing (:mod:`tetherlift.studies.experiment_timing`), as a table, with the command
that flies the timed variant."""

from __future__ import annotations

import shlex

from tetherlift.errors import ConfigError
from tetherlift.scenarios.config import load_scenario
from tetherlift.studies.experiment_timing import (
    MISSION,
    PAPER_STAGES_S,
    PAPER_TRANSPORT_S,
    paper_timing,
    with_cruise,
)

COLUMNS = (
    ("approach_speed_m_s", "cruise m/s", "{:.3f}"),
    ("transport_s", "transport s", "{:.1f}"),
    ("approach_s", "approach s", "{:.1f}"),
    ("among_obstacles_s", "obstacles s", "{:.1f}"),
    ("final_s", "final s", "{:.1f}"),
    ("path_m", "path m", "{:.2f}"),
    ("mean_speed_m_s", "mean m/s", "{:.3f}"),
    ("peak_speed_m_s", "peak m/s", "{:.3f}"),
)


def _cell(row: dict, key: str, form: str) -> str:
    value = row.get(key)
    return "-" if value is None else form.format(value)


def run() -> int:
    """Fly the built-in at its default cruise and search the paper's timing; print the
    table. Returns the exit code (0)."""
    try:
        default, timed = paper_timing()
    except RuntimeError as error:
        raise ConfigError(str(error)) from error
    paper = dict(zip(("approach_s", "among_obstacles_s", "final_s"), PAPER_STAGES_S, strict=True))
    paper["transport_s"] = PAPER_TRANSPORT_S
    rows = (("paper (Section VI)", paper), ("default cruise", default), ("paper's timing", timed))
    print(f"| run | {' | '.join(title for _, title, _ in COLUMNS)} |")
    print("|---|" + "---:|" * len(COLUMNS))
    for name, row in rows:
        print(f"| {name} | {' | '.join(_cell(row, k, f) for k, _, f in COLUMNS)} |")
    variant = with_cruise(load_scenario(MISSION), timed["approach_speed_m_s"])
    command = [
        "tetherlift",
        "run",
        MISSION,
        "--set",
        f"planner.approach_speed_m_s={timed['approach_speed_m_s']:.4f}",
        "--set",
        f"duration={variant.duration:g}",
    ]
    print(f"\nthe paper's timing: {shlex.join(command)}")
    print(f"straight distance of the centroid to the target: {default['distance_m']:.2f} m")
    return 0

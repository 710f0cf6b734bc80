"""The paper's Fig. 4 as a measurement: how often a slim cylinder dead ahead passes between the
UAVs (the team splits around it), against the weight c of the team's terms in J2 and against
the range of the team's obstacle term.

The mission is the built-in ``slim-cylinder-4uav`` (a 4-UAV square 8 m wide, a cylinder of
radius 0.8 m on its route). A run *splits* when the cylinder's centre is ever inside the
UAVs' xy polygon (``obstacle_in_polygon_s > 0``); each point of the study is flown for every
lateral offset of the cylinder in ``offsets_m`` (its x, across the route), and its shares and
mean time inside are taken over those offsets. Both forms of the team's obstacle term are
flown: the paper's (3), on the centroid's clearance (``planner.team_footprint: false``), and
this package's, on the footprint of the UAVs and the estimated payload. Two sweeps:

- ``sweep = "c"``: every c in ``c_values`` at each form's default range
  (``planner.team_obstacle_range_m``, see :mod:`tetherlift.plan.gains`);
- ``sweep = "range"``: every range in ``range_fractions`` (in the start formation's reach,
  its farthest UAV from the centroid, 5.66 m here; the square's half-width is 4 m) at each c
  in ``range_c_values``.

The potentials alone are measured: the planner's route ahead is off
(``planner.route_ahead: false``; with it the team routes round the cylinder before it gets
there). Each sweep is one :func:`~tetherlift.studies.sweep.run_sweep`.
"""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from tetherlift.scenarios.config import load_scenario, validate_scenario
from tetherlift.scenarios.mission import build_loop
from tetherlift.studies.sweep import run_sweep

MISSION = "slim-cylinder-4uav"
C_VALUES = (0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 0.9)
OFFSETS_M = (-2.0, -1.0, -0.4, 0.4, 1.0, 2.0)
RANGE_FRACTIONS = (0.25, 0.5, 0.75, 1.0, 1.5, 2.0)  # of the formation's reach
RANGE_C_VALUES = (0.1, 0.5, 0.9)

FORMS = {False: "centroid (paper)", True: "footprint"}
COLOURS = {"centroid (paper)": "crimson", "footprint": "tab:blue"}


def formation_reach_m(scenario) -> float:
    """The start formation's reach: the largest xy distance of a UAV from the UAVs' centroid
    (m), which the team knows of itself."""
    xy = np.asarray(scenario.uavs, dtype=float)[:, :2]
    return float(np.max(np.linalg.norm(xy - xy.mean(axis=0), axis=1)))


def _default_ranges(scenario) -> dict[bool, float]:
    """Each form's default team range (m), as the planner resolves it."""
    ranges = {}
    for form in FORMS:
        data = scenario.model_dump()
        data["planner"] = {**data["planner"], "team_footprint": form}
        ranges[form] = build_loop(validate_scenario(data)).planner_gains.team_obstacle_range_m
    return ranges


def _row(sweep: str, form: bool, c: float, team_range_m: float, reach_m: float, runs) -> dict:
    inside = [r.get("obstacle_in_polygon_s", 0.0) for r in runs]
    return {
        "sweep": sweep,
        "team_term": FORMS[form],
        "c": c,
        "team_range_m": round(team_range_m, 4),
        "range_over_reach": round(team_range_m / reach_m, 4),
        "runs": len(runs),
        "split_share": sum(s > 0.0 for s in inside) / len(runs),
        "mean_obstacle_in_polygon_s": sum(inside) / len(runs),
        "reached_share": sum(bool(r.get("reached_target")) for r in runs) / len(runs),
        "collision_share": sum(r.get("collisions", 1) > 0 for r in runs) / len(runs),
    }


def split_study(
    c_values=C_VALUES,
    offsets_m=OFFSETS_M,
    range_fractions=RANGE_FRACTIONS,
    range_c_values=RANGE_C_VALUES,
    jobs: int = 1,
) -> list[dict]:
    """One row per sweep, form of the team term, c and range: ``sweep`` ("c" or "range"),
    ``team_term``, ``c``, ``team_range_m``, ``range_over_reach``, ``runs``, ``split_share``
    (0-1), the mean ``obstacle_in_polygon_s`` (s), ``reached_share`` and ``collision_share``
    (any contact of any kind). An empty ``range_fractions`` or ``c_values`` skips that sweep."""
    base = load_scenario(MISSION)
    reach = formation_reach_m(base)
    common = [("planner.route_ahead", [False]), ("planner.team_footprint", list(FORMS))]
    offsets = [("obstacles.0.center.0", list(offsets_m))]
    rows = []
    if c_values:
        defaults = _default_ranges(base)
        runs = run_sweep(base, [*common, ("planner.c", list(c_values)), *offsets], jobs)
        for form in FORMS:
            for c in c_values:
                mine = [
                    r for r in runs if r["planner.c"] == c and r["planner.team_footprint"] == form
                ]
                rows.append(_row("c", form, c, defaults[form], reach, mine))
    if range_fractions:
        ranges = [f * reach for f in range_fractions]
        axes = [
            *common,
            ("planner.c", list(range_c_values)),
            ("planner.team_obstacle_range_m", ranges),
            *offsets,
        ]
        runs = run_sweep(base, axes, jobs)
        for form in FORMS:
            for c in range_c_values:
                for span in ranges:
                    mine = [
                        r
                        for r in runs
                        if r["planner.c"] == c
                        and r["planner.team_footprint"] == form
                        and r["planner.team_obstacle_range_m"] == span
                    ]
                    rows.append(_row("range", form, c, span, reach, mine))
    return rows


def write_split_study(rows: list[dict], out_dir: Path) -> list[Path]:
    """``fig4_split.csv`` and ``fig4_split.png`` in ``out_dir``: the share of split runs and
    the mean time with the cylinder inside the polygon, against c (left) and against the team
    term's range (right, one line per c)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    table = out_dir / "fig4_split.csv"
    with table.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    by_c = [r for r in rows if r["sweep"] == "c"]
    by_range = [r for r in rows if r["sweep"] == "range"]
    panels = [p for p in (by_c, by_range) if p]
    fig, axes = plt.subplots(2, len(panels), figsize=(6.0 * len(panels), 6.5), squeeze=False)
    column = 0
    if by_c:
        for form, colour in COLOURS.items():
            mine = [r for r in by_c if r["team_term"] == form]
            c = [r["c"] for r in mine]
            label = f"{form}, range {mine[0]['team_range_m']:.1f} m"
            axes[0, 0].plot(c, [r["split_share"] for r in mine], "o-", color=colour, label=label)
            axes[1, 0].plot(c, [r["mean_obstacle_in_polygon_s"] for r in mine], "o-", color=colour)
        for ax in axes[:, 0]:
            ax.set_xscale("log")
            ax.set_xlabel("c (weight of the team's terms in J2)")
        axes[0, 0].set_title("against c, at each form's default range")
        column = 1
    if by_range:
        styles = ("o-", "s--", "^:")
        for form, colour in COLOURS.items():
            for k, c in enumerate(sorted({r["c"] for r in by_range})):
                mine = [r for r in by_range if r["team_term"] == form and r["c"] == c]
                x = [r["range_over_reach"] for r in mine]
                style = styles[k % len(styles)]
                label = f"{form}, c = {c:g}"
                axes[0, column].plot(
                    x, [r["split_share"] for r in mine], style, color=colour, label=label
                )
                axes[1, column].plot(
                    x, [r["mean_obstacle_in_polygon_s"] for r in mine], style, color=colour
                )
        for ax in axes[:, column]:
            ax.set_xlabel("range of the team's obstacle term / the formation's reach")
        axes[0, column].set_title("against the team term's range")
    for ax in axes[0]:
        ax.set_ylabel(f"share of split runs (n = {rows[0]['runs']} each)")
        ax.set_ylim(-0.05, 1.05)
        ax.legend(fontsize=7, loc="best")
    for ax in axes[1]:
        ax.set_ylabel("mean time with the cylinder inside (s)")
    for ax in axes.ravel():
        ax.grid(alpha=0.3, which="both")
    fig.suptitle("Fig. 4 measured: a slim cylinder dead ahead of a 4-UAV square")
    fig.tight_layout()
    figure = out_dir / "fig4_split.png"
    fig.savefig(figure, dpi=120)
    plt.close(fig)
    return [table, figure]

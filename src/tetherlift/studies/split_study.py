"""The paper's Fig. 4 as a measurement: how often a slim cylinder dead ahead passes between the
UAVs (the team splits around it), against the weight c of the team's terms in J2.

The mission is the built-in ``slim-cylinder-4uav`` (a 4-UAV square 8 m wide, a cylinder of
radius 0.8 m on its route), flown for every c in ``c_values`` and every lateral offset of the
cylinder in ``offsets_m`` (its x, across the route). A run *splits* when the cylinder's centre
is ever inside the UAVs' xy polygon (``obstacle_in_polygon_s > 0``); the share of split runs
is taken over the offsets at each c. Both forms of the team's obstacle term are flown: the
paper's (3), on the centroid's clearance (``planner.team_footprint: false``), and this
package's, on the footprint of the UAVs and the estimated payload. The potentials alone are
measured: the planner's route ahead is off (``planner.route_ahead: false``; with it the team
routes round the cylinder before it gets there). The runs are one
:func:`~tetherlift.studies.sweep.run_sweep`.
"""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from tetherlift.scenarios.config import load_scenario
from tetherlift.studies.sweep import run_sweep

MISSION = "slim-cylinder-4uav"
C_VALUES = (0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 0.9)
OFFSETS_M = (-2.0, -1.0, -0.4, 0.4, 1.0, 2.0)


FORMS = {False: "centroid (paper)", True: "footprint"}


def split_study(c_values=C_VALUES, offsets_m=OFFSETS_M, jobs: int = 1) -> list[dict]:
    """One row per form of the team term and c: ``team_term``, ``c``, ``runs``,
    ``split_share`` (0-1), ``reached_share``, ``collision_share`` (any contact of any kind)
    and the mean ``obstacle_in_polygon_s``."""
    axes = [
        ("planner.route_ahead", [False]),
        ("planner.team_footprint", list(FORMS)),
        ("planner.c", list(c_values)),
        ("obstacles.0.center.0", list(offsets_m)),
    ]
    runs = run_sweep(load_scenario(MISSION), axes, jobs)
    rows = []
    for form, c in ((form, c) for form in FORMS for c in c_values):
        mine = [r for r in runs if r["planner.c"] == c and r["planner.team_footprint"] == form]
        inside = [r.get("obstacle_in_polygon_s", 0.0) for r in mine]
        rows.append(
            {
                "team_term": FORMS[form],
                "c": c,
                "runs": len(mine),
                "split_share": sum(s > 0.0 for s in inside) / len(mine),
                "reached_share": sum(bool(r.get("reached_target")) for r in mine) / len(mine),
                "collision_share": sum(r.get("collisions", 1) > 0 for r in mine) / len(mine),
                "mean_obstacle_in_polygon_s": sum(inside) / len(mine),
            }
        )
    return rows


def write_split_study(rows: list[dict], out_dir: Path) -> list[Path]:
    """``fig4_split.csv`` and ``fig4_split.png`` (the shares against c) in ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    table = out_dir / "fig4_split.csv"
    with table.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    fig, ax = plt.subplots(figsize=(6.5, 4.0))
    for form, colour in zip(FORMS.values(), ("crimson", "tab:blue"), strict=True):
        mine = [r for r in rows if r["team_term"] == form]
        c = [r["c"] for r in mine]
        ax.plot(c, [r["split_share"] for r in mine], "o-", color=colour, label=f"{form}: split")
        ax.plot(
            c,
            [r["collision_share"] for r in mine],
            "s--",
            color=colour,
            alpha=0.6,
            label=f"{form}: any contact",
        )
    ax.set_xscale("log")
    ax.set_xlabel("c (weight of the team's terms in J2)")
    ax.set_ylabel(f"share of runs (n = {rows[0]['runs']} per c)")
    ax.set_ylim(-0.05, 1.05)
    ax.set_title("Fig. 4 measured: a slim cylinder dead ahead of a 4-UAV square")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    figure = out_dir / "fig4_split.png"
    fig.savefig(figure, dpi=120)
    plt.close(fig)
    return [table, figure]

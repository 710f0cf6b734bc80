"""Planners and controllers compared on the same physics: the table the paper never made.

Every scenario is flown under every planner kind and every controller kind asked for (the
scenario's own fields carried over where the kind has them: the paper's k1, k2, k3, c stay);
each run gives one row of :data:`COLUMNS`, from :func:`~tetherlift.analysis.metrics.
compute_metrics`. ``success`` is the target reached with no contact of any kind.
"""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from tetherlift.analysis.metrics import mission_succeeded
from tetherlift.errors import ConfigError
from tetherlift.outputs import atomic_path, owned_dir, write_text_atomic
from tetherlift.scenarios.config import Scenario, validate_scenario
from tetherlift.scenarios.kinds import CONTROLLER_KINDS, PLANNER_KINDS
from tetherlift.studies.engine import fly_many

COLUMNS = (
    ("success", "success"),
    ("arrival_time_s", "arrival [s]"),
    ("collisions", "collisions"),
    ("tension_spread_final", "spread final"),
    ("tension_spread_mean", "spread mean"),
    ("J1_final", "J1 final [N^2]"),
    ("max_tension_N", "peak tension [N]"),
    ("max_thrust_N", "peak thrust [N]"),
    ("mean_thrust_N", "mean thrust [N]"),
    ("thrust_impulse_Ns", "thrust impulse [N s]"),
    ("team_endurance_s", "team endurance [s]"),
    ("payload_swing_max_deg", "swing max [deg]"),
    ("payload_swing_rms_deg", "swing RMS [deg]"),
)
PLOTTED = ("tension_spread_final", "tension_spread_mean", "payload_swing_rms_deg", "arrival_time_s")


def _section(spec, kind: str, models: dict) -> dict:
    """The scenario's set fields of a planner or controller that ``kind`` also has."""
    if kind not in models and ":" not in kind:
        raise ConfigError(f"kind {kind!r}: not one of {', '.join(models)} nor module:Class")
    own = spec.model_dump(exclude_unset=True)
    known = models[kind].model_fields if kind in models else {}
    return {"kind": kind, **{k: v for k, v in own.items() if k in known and k != "kind"}}


def choice_scenario(base: Scenario, planner: str, controller: str) -> Scenario:
    """``base`` flown with the planner and the controller of these kinds."""
    data = base.model_dump(mode="json", exclude_unset=True)
    data["planner"] = _section(base.planner, planner, PLANNER_KINDS)
    data["controller"] = _section(base.controller, controller, CONTROLLER_KINDS)
    data["name"] = f"{base.name}[{planner}, {controller}]"
    return validate_scenario(data, f"{base.name} with {planner} and {controller}")


def compare(
    scenarios: list[Scenario], planners: list[str], controllers: list[str], jobs: int = 1
) -> list[dict]:
    """One row per scenario, planner and controller: the choice, then :data:`COLUMNS`."""
    choices = [(s, p, c) for s in scenarios for p in planners for c in controllers]
    flown = fly_many([choice_scenario(s, p, c) for s, p, c in choices], jobs)
    rows = []
    for (scenario, planner, controller), metrics in zip(choices, flown, strict=True):
        row = {"scenario": scenario.name, "planner": planner, "controller": controller}
        metrics["success"] = mission_succeeded(metrics)
        row.update({key: metrics.get(key) for key, _ in COLUMNS})
        rows.append(row)
    return rows


def _cell(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    return f"{value:.3g}"


def markdown_table(rows: list[dict]) -> str:
    """The rows as a Markdown table."""
    head = ["scenario", "planner", "controller", *(label for _, label in COLUMNS)]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["scenario"], r["planner"], r["controller"]]
        cells += [_cell(r[key]) for key, _ in COLUMNS]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


SUMMARISED = (
    ("tension_spread_final", "spread final"),
    ("tension_spread_mean", "spread mean"),
    ("payload_swing_rms_deg", "swing RMS [deg]"),
    ("max_tension_N", "peak tension [N]"),
    ("arrival_time_s", "arrival [s]"),
    ("team_endurance_s", "team endurance [s]"),
)


def summary_table(rows: list[dict]) -> str:
    """Per planner and controller over all the scenarios: successes, and the median of each
    of :data:`SUMMARISED` (over the runs that have it), as Markdown."""
    choices = list(dict.fromkeys((r["planner"], r["controller"]) for r in rows))
    head = ["planner", "controller", "success", *(f"{label} (median)" for _, label in SUMMARISED)]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for planner, controller in choices:
        runs = [r for r in rows if (r["planner"], r["controller"]) == (planner, controller)]
        cells = [planner, controller, f"{sum(bool(r['success']) for r in runs)}/{len(runs)}"]
        for key, _ in SUMMARISED:
            values = [r[key] for r in runs if r[key] is not None]
            cells.append(_cell(float(np.median(values))) if values else "-")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_compare(rows: list[dict], out_dir: Path) -> list[Path]:
    """``compare.csv``, ``compare.md`` (the rows, then :func:`summary_table`) and
    ``compare.png`` (the :data:`PLOTTED` metrics per scenario, one bar per planner and
    controller) in ``out_dir``."""
    owned_dir(out_dir)
    paths = [out_dir / "compare.csv", out_dir / "compare.md", out_dir / "compare.png"]
    with atomic_path(paths[0]) as temporary, temporary.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    write_text_atomic(paths[1], markdown_table(rows) + "\n" + summary_table(rows))
    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    choices = list(dict.fromkeys(f"{r['planner']} / {r['controller']}" for r in rows))
    labels = dict(COLUMNS)
    fig, axes = plt.subplots(1, len(PLOTTED), figsize=(4.2 * len(PLOTTED), 3.8))
    width = 0.8 / len(choices)
    for ax, key in zip(axes, PLOTTED, strict=True):
        for j, choice in enumerate(choices):
            values = []
            for name in scenarios:
                match = [r for r in rows if r["scenario"] == name]
                match = [r for r in match if f"{r['planner']} / {r['controller']}" == choice]
                value = match[0][key] if match else None
                values.append(np.nan if value is None else value)
            x = np.arange(len(scenarios)) + (j - (len(choices) - 1) / 2) * width
            ax.bar(x, values, width, label=choice)
        ax.set_xticks(np.arange(len(scenarios)), scenarios, rotation=30, ha="right", fontsize=7)
        ax.set_title(labels[key], fontsize=9)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    with atomic_path(paths[2]) as temporary:
        fig.savefig(temporary, dpi=110)
    plt.close(fig)
    return paths

"""A campaign's results report: success rates with their uncertainty, the distributions of
the key metrics, and the worst missions with the command that replays each.

Success is the mission's ``outcome``: the target reached with no contact of any kind, or the
payload set down safely after a UAV stopped following (``landed_safely``). Each rate comes
with its Wilson 95 % interval (``scipy.stats.binomtest``), per team class, layout, fault and
payload when the campaign's table has them (``set.class``, ``set.layout``, ``set.fault``,
``set.payload``), per value of each of its grid's axes, and overall. Where the missions
carry a rigid payload, the same rates again for success with the payload's tilt within
``TILT_LIMIT_DEG`` all flight (``payload_tilt_max_deg``). The team's loss calls are judged
against the faults injected: false calls, faults never called, and the calls' delays.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
from scipy.stats import binomtest

from tetherlift.analysis.metrics import mission_succeeded
from tetherlift.errors import ConfigError

GROUPS = ("set.class", "set.layout", "set.fault", "set.payload")
NOT_GROUPS = ("set.generator_seed",)  # settings of every mission its own
MAX_GROUP_VALUES = 12  # a setting with more distinct values is a draw, not an axis
TILT_LIMIT_DEG = 10.0
KEY_METRICS = (
    "tension_spread_final",
    "estimator_rms_share",
    "payload_in_hull_fraction",
    "min_cable_clearance_m",
    "payload_swing_rms_deg",
    "payload_tilt_max_deg",
    "arrival_time_s",
)
WORST = 5


def _rate(rows: list[dict], passed=mission_succeeded) -> tuple[int, int, float, float]:
    k, n = sum(passed(r) for r in rows), len(rows)
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    return k, n, float(ci.low), float(ci.high)


def _fault_by_class(rows: list[dict]) -> list[str]:
    """The success of each fault class in each team class, as a table (none unless the
    campaign has more than one of both)."""
    faults = sorted({r["set.fault"] for r in rows if r.get("set.fault") is not None})
    classes = sorted({r["set.class"] for r in rows if r.get("set.class") is not None})
    if len(faults) < 2 or len(classes) < 2:
        return []
    lines = ["", "## Success by fault and team class", ""]
    lines += ["| fault | " + " | ".join(classes) + " |", "|---|" + "---|" * len(classes)]
    for fault in faults:
        cells = []
        for team in classes:
            cell = [r for r in rows if r.get("set.fault") == fault and r.get("set.class") == team]
            k = sum(mission_succeeded(r) for r in cell)
            cells.append(f"{k}/{len(cell)} ({k / len(cell):.0%})" if cell else "-")
        lines.append(f"| {fault} | " + " | ".join(cells) + " |")
    return lines


def _loss_calls(rows: list[dict]) -> list[str]:
    """The team's loss calls judged against the faults the missions injected (the metrics'
    ``false_loss_calls``, ``missed_faults`` and ``loss_call_delay_max_s``): the missions
    with a false call, those with a fault never called, and the calls' delays per fault
    (none for a campaign whose table predates them)."""
    judged = [r for r in rows if r.get("false_loss_calls") is not None]
    if not judged:
        return []
    false = [r for r in judged if r["false_loss_calls"] > 0]
    clean = [r for r in judged if r.get("set.fault") in (None, "none")]
    clean_false = [r for r in clean if r["false_loss_calls"] > 0]
    missed = [r for r in judged if r.get("missed_faults")]
    lines = ["", "## Loss calls", ""]
    lines.append(f"- missions with a false call: {len(false)} of {len(judged)}")
    if clean:
        lines.append(f"- of those without a fault: {len(clean_false)} of {len(clean)}")
    lines.append(f"- missions with a fault never called: {len(missed)}")
    for r in false[:WORST]:
        lines.append(f"  - false call: {r['mission']} ({r.get('set.fault') or 'no fault'})")
    delays: dict[str, list[float]] = {}
    for r in judged:
        if r.get("loss_call_delay_max_s") is not None:
            delays.setdefault(r.get("set.fault") or "-", []).append(r["loss_call_delay_max_s"])
    if delays:
        lines += ["", "Delay of the calls (s, the longest of each mission), per fault:", ""]
        lines += ["| fault | missions | median | 95 % | 99 % | max |", "|---|---|---|---|---|---|"]
        for fault, values in sorted(delays.items()):
            q = np.percentile(values, [50, 95, 99, 100])
            lines.append(f"| {fault} | {len(values)} | " + " | ".join(f"{x:.3f}" for x in q) + " |")
    return lines


def _level(row: dict) -> bool:
    return mission_succeeded(row) and row["payload_tilt_max_deg"] <= TILT_LIMIT_DEG


def _groups(rows: list[dict]) -> list[str]:
    """The settings to break the rates down by: GROUPS, then the grid's axes."""
    axes = sorted({k for r in rows for k in r if k.startswith("set.")} - set(GROUPS))
    axes = [a for a in axes if a not in NOT_GROUPS]
    return list(GROUPS) + [
        a for a in axes if len({str(r.get(a)) for r in rows}) <= MAX_GROUP_VALUES
    ]


def _rates(rows: list[dict], passed) -> list[str]:
    """The table of ``passed``'s rate overall and per value of each group."""
    lines = ["| group | value | success | rate | 95 % interval |", "|---|---|---|---|---|"]
    k, n, lo, hi = _rate(rows, passed)
    lines.append(f"| all | | {k}/{n} | {k / n:.1%} | {lo:.1%} - {hi:.1%} |")
    for group in _groups(rows):
        values = sorted({r[group] for r in rows if r.get(group) is not None}, key=str)
        for value in values:
            k, n, lo, hi = _rate([r for r in rows if r.get(group) == value], passed)
            name = group.removeprefix("set.")
            lines.append(f"| {name} | {value} | {k}/{n} | {k / n:.1%} | {lo:.1%} - {hi:.1%} |")
    return lines


def campaign_report(out: Path) -> str:
    """The report of the campaign in ``out`` as Markdown."""
    path = out / "campaign.parquet"
    if not path.is_file():
        raise ConfigError(f"report: no campaign.parquet in {str(out)!r} (run the campaign first)")
    rows = pq.read_table(path).to_pylist()
    if not rows:
        raise ConfigError(f"report: {str(path)!r} has no missions")
    lines = [f"# Campaign report: {out.name}", "", "## Success (Wilson 95 % intervals)", ""]
    lines += _rates(rows, mission_succeeded)
    rigid = [r for r in rows if r.get("payload_tilt_max_deg") is not None]
    if rigid:
        lines += ["", f"## Rigid payloads: success with the tilt within {TILT_LIMIT_DEG:g} degrees"]
        lines += ["", *_rates(rigid, _level)]
    lines += _fault_by_class(rows)
    lines += _loss_calls(rows)
    lines += ["", "## Key metrics (over the missions that have them)", ""]
    lines += ["| metric | min | 5 % | median | 95 % | max |", "|---|---|---|---|---|---|"]
    for key in KEY_METRICS:
        values = np.array([r[key] for r in rows if r.get(key) is not None], dtype=float)
        if values.size:
            q = np.percentile(values, [0, 5, 50, 95, 100])
            lines.append(f"| {key} | " + " | ".join(f"{x:.3g}" for x in q) + " |")
    failed = [r for r in rows if not mission_succeeded(r)]
    failed.sort(key=lambda r: (r.get("collisions") or 0, r.get("tension_spread_final") or 0))
    lines += ["", f"## Worst missions ({len(failed)} failed)", ""]
    for r in failed[::-1][:WORST]:
        why = []
        if not r.get("completed"):
            why.append("diverged")
        if not r.get("reached_target"):
            why.append("did not reach the target")
        if r.get("collisions"):
            why.append(f"{r['collisions']} contacts")
        scenario = out / "missions" / r["mission"] / "scenario.yaml"
        lines.append(f"- {r['mission']}: {', '.join(why)}: `tetherlift run {scenario}`")
    return "\n".join(lines) + "\n"

"""Write the documentation's results pages (``docs/results/``) from the commands that
measure them: ``make results`` (all), or ``python tools/results.py NAME...`` for some.

Every page says which command wrote it and on which commit, and holds nothing typed by hand:
the tables are the commands' own output. Long ones (the fault campaign, about half an hour
on two cores) keep their raw output under ``results/`` so that a rerun resumes.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import json
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np

from tetherlift.plan.formation import start_ring
from tetherlift.scenarios.config import builtin_names, load_scenario
from tetherlift.studies.split_study import MISSION, OFFSETS_M, formation_reach_m

ROOT = Path(__file__).resolve().parents[1]
PAGES = ROOT / "docs" / "results"
TETHERLIFT = [sys.executable, "-m", "tetherlift"]
BUILTINS = builtin_names()


def _commit() -> str:
    """The commit the pages are measured on, ``-dirty`` when the code differs from it (the
    results pages themselves do not count: they are what this writes)."""
    git = ["git", "-C", str(ROOT)]
    head = subprocess.run([*git, "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    changed = subprocess.run(
        [*git, "status", "--porcelain", "--", ".", ":!docs/results"],
        capture_output=True,
        text=True,
    )
    return (head.stdout.strip() or "unknown") + ("-dirty" if changed.stdout.strip() else "")


def _run(arguments: list[str]) -> str:
    done = subprocess.run(TETHERLIFT + arguments, cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"results: tetherlift {shlex.join(arguments)} failed:\n{done.stderr}")
    return done.stdout


def _page(
    name: str,
    title: str,
    commands: list[list[str]],
    body: str,
    about: str,
    program: str = "tetherlift",
) -> None:
    shown = "\n".join(f"    {program} {shlex.join(c)}" for c in commands)
    day = datetime.date.today().isoformat()
    header = (
        f"# {title}\n\n{about}\n\nWritten by `make results` on {day}, at commit "
        f"`{_commit()}`, from:\n\n{shown}\n\n"
    )
    (PAGES / f"{name}.md").write_text(header + body.rstrip() + "\n")
    print(f"results: wrote docs/results/{name}.md")


def builtins() -> None:
    """The built-in missions' headline metrics."""
    out = ROOT / "results" / "builtins"
    rows = {}
    for name in BUILTINS:
        _run(["run", name, "--no-figures", "--out", str(out / name)])
        rows[name] = json.loads((out / name / "metrics.json").read_text())
    keys = [
        "outcome",
        "arrival_time_s",
        "collisions",
        "min_obstacle_clearance_m",
        "min_cable_clearance_m",
        "obstacle_in_polygon_s",
        "payload_in_hull_fraction",
        "tension_spread_initial",
        "tension_spread_final",
        "J1_initial",
        "J1_final",
        "estimator_rms_share",
        "tracking_rms_m",
        "slack_events",
        "payload_tilt_max_deg",
        "payload_tilt_rms_deg",
    ]
    lines = ["| metric | " + " | ".join(BUILTINS) + " |", "|---|" + "---:|" * len(BUILTINS)]
    for key in keys:
        cells = [_cell(rows[name].get(key)) for name in BUILTINS]
        lines.append(f"| {key} | " + " | ".join(cells) + " |")
    commands = [["run", name, "--no-figures"] for name in BUILTINS]
    about = "Each built-in mission flown once by the default planner and controller."
    _page("builtins", "The built-in missions", commands, "\n".join(lines), about)


def _cell(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool | str | int):
        return str(value)
    return f"{value:.3g}"


def compare() -> None:
    """Every planner under both controllers on the built-ins and 12 generated missions."""
    out = ROOT / "results" / "compare"
    command = ["compare", *BUILTINS, "--random", "12", "--controllers", "smc,geometric"]
    command += ["--jobs", "2", "--out", str(out.relative_to(ROOT))]
    _run(command)
    about = "Every planner kind under both controllers: every run, then the summary per suite."
    table = (out / "compare.md").read_text()
    _page("compare", "Planners and controllers compared", [command], table, about)


def _campaign_page(name: str, file: str, title: str, about: str) -> None:
    """A page of a campaign file's report (the campaign resumes from ``results/NAME``)."""
    out = (ROOT / "results" / name).relative_to(ROOT)
    campaign = ["campaign", file, "--out", str(out)]
    _run([*campaign, "--no-progress"])
    report = ["report", str(out)]
    body = _run(report).split("\n", 1)[1]  # the report's own title is this page's
    _page(name, title, [campaign, report], body, about)


def faults() -> None:
    """The fault campaign: every fault class in every team class."""
    about = "Success per fault class and team class (a Wilson interval for each rate)."
    _campaign_page("faults", "examples/faults-campaign.yaml", "Faults and team classes", about)


def random() -> None:
    """1,000 generated missions without faults, every team class and layout."""
    about = (
        "1,000 generated missions without faults: success per team class and layout (a "
        "Wilson interval for each rate)."
    )
    _campaign_page("random", "examples/random-campaign.yaml", "1,000 random missions", about)


def wind() -> None:
    """Field teams in gusty wind: the tension estimate and the final spread."""
    about = (
        "Random field teams with lab sensors in 5 m/s wind from a random heading with 1 m/s "
        "gusts: what the air separation leaves of the tension estimate's error and the spread."
    )
    _campaign_page("wind", "examples/wind-campaign.yaml", "Field teams in wind", about)


def rigid() -> None:
    """Generated rigid-payload missions: the paper's planner against keeping level."""
    about = (
        "50 generated missions with a rigid plate under the team (every team class and "
        "layout), each flown by the paper's planner (`planner.keep_level: false`) and by the "
        "planner keeping the plate level (`true`), all other gains at their defaults: success, "
        "and success with the plate within 10 degrees of level all flight."
    )
    _campaign_page("rigid", "examples/rigid-campaign.yaml", "Rigid payloads kept level", about)


def speed() -> None:
    """The benchmarks, on this machine."""
    rows = []
    commands = [["bench", "sim"], ["bench", "loop"], ["bench", "env", "--num-envs", "64"]]
    for command in commands:
        for line in _run(command).splitlines():
            if line.startswith("{"):
                rows.append(json.loads(line))
    lines = []
    for bench in dict.fromkeys(row["bench"] for row in rows):  # one table per benchmark
        group = [row for row in rows if row["bench"] == bench]
        keys = [k for k in dict.fromkeys(k for row in group for k in row) if k != "bench"]
        lines += [f"## bench {bench}", "", "| " + " | ".join(keys) + " |"]
        lines.append("|" + "---|" * len(keys))
        lines += ["| " + " | ".join(_cell(row.get(k)) for k in keys) + " |" for row in group]
        lines.append("")
    about = (
        "The benchmarks' own figures, one row per team size (`tetherlift bench --help` says "
        "what each benchmark times; the speed guide explains the columns); times depend on "
        "the machine and on what else it runs."
    )
    _page("speed", "Speed", commands, "\n".join(lines), about)


def _holds_from(rows: list[dict], key: str) -> str:
    """The smallest ``key`` from which no run of ``rows`` (sorted by it) splits, or "none"."""
    values = [row[key] for row in rows]
    for k, value in enumerate(values):
        if all(row["split_share"] == 0.0 for row in rows[k:]):
            return f"{value:g}"
    return "none"


def fig4() -> None:
    """The Fig. 4 study: splits against c and against the team term's range, both forms."""
    out = PAGES / "fig4"
    command = ["fig4", "--jobs", "2", "--out", str(out.relative_to(ROOT))]
    _run(command)
    with (out / "fig4_split.csv").open() as f:
        rows = [
            {k: v if k in ("sweep", "team_term") else float(v) for k, v in row.items()}
            for row in csv.DictReader(f)
        ]
    keys = ["team_term", "c", "team_range_m", "range_over_reach", "split_share"]
    keys += ["mean_obstacle_in_polygon_s", "collision_share", "reached_share"]
    lines = ["![Fig. 4 measured](fig4/fig4_split.png)", ""]
    lines += ["From which value on no run splits:", ""]
    lines += ["| team term | against c (default range) | against range / reach, at c |"]
    lines.append("|---|---|---|")
    for form in dict.fromkeys(row["team_term"] for row in rows):
        by_c = [row for row in rows if row["sweep"] == "c" and row["team_term"] == form]
        by_range = [row for row in rows if row["sweep"] == "range" and row["team_term"] == form]
        ranges = ", ".join(
            f"{_holds_from([r for r in by_range if r['c'] == c], 'range_over_reach')} at {c:g}"
            for c in dict.fromkeys(r["c"] for r in by_range)
        )
        lines.append(f"| {form} | c = {_holds_from(by_c, 'c')} | {ranges} |")
    for sweep, title in (("c", "Against c"), ("range", "Against the team term's range")):
        lines += ["", f"## {title}", "", "| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
        lines += [
            "| " + " | ".join(_cell(row[k]) for k in keys) + " |"
            for row in rows
            if row["sweep"] == sweep
        ]
    mission = load_scenario(MISSION)
    half_width = start_ring(np.asarray(mission.uavs, dtype=float))[1]
    about = (
        f"The paper's Fig. 4 measured on `{MISSION}` (a 4-UAV formation of reach "
        f"{formation_reach_m(mission):.2f} m and half-width {half_width:.2f} m; a "
        f"{mission.obstacles[0].radius:g} m cylinder on the route, "
        f"{len(OFFSETS_M)} lateral offsets per point): how "
        "often the cylinder passes between the UAVs (`split_share`) and for how long "
        "(`mean_obstacle_in_polygon_s`), for the printed centroid form of the team's obstacle "
        "term and this package's footprint form. `range_over_reach` is the team term's range "
        "over the formation's reach (its farthest UAV from the centroid); `planner.gains` "
        "explains each form's default range. `tetherlift fig4 --help` and "
        "`tetherlift.studies.split_study` say how the runs are made."
    )
    _page("fig4", "Fig. 4: c and the team term's range", [command], "\n".join(lines), about)


def experiment() -> None:
    """The lab transport's timing against the paper's, and the variant that flies it."""
    command = ["experiment"]
    body = _run(command)
    about = (
        "The paper's lab transport (Section VI: three stages, from 35.5 s to 65 s) against "
        "the built-in `paper-experiment-3uav`, timed from the planner's start (after the "
        "take-off and the hold) to `arrival_time_s`. Its stages: until the obstacle part of "
        "J2 first rises above zero, until it last does, and the final approach. The paper "
        "gives neither its target potential nor a speed; this package derives the cruise "
        "speed from the team's size (`planner.gains`), and `tetherlift experiment` searches "
        "the cruise speed that takes the paper's time. The first stage is empty here because "
        "the ground robot drives from the take-off on: when the transport starts it is "
        "already within range of the team's footprint (the paper does not say when its robot "
        "started). The last line is the command that flies the paper's timing."
    )
    _page("experiment", "The lab transport's timing", [command], body, about)


def learning() -> None:
    """The training example: the planner alone and corrected on its held-out missions."""
    command = ["examples/train_correction.py"]
    done = subprocess.run([sys.executable, *command], cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"results: python {shlex.join(command)} failed:\n{done.stderr}")
    figures = json.loads(done.stdout.splitlines()[0])
    alone, corrected = figures["planner_alone_returns"], figures["with_correction_returns"]
    lines = ["| held-out seed | planner alone | corrected |", "|---:|---:|---:|"]
    for seed, a, c in zip(figures["held_out_seeds"], alone, corrected, strict=True):
        lines.append(f"| {seed} | {a:.1f} | {c:.1f} |")
    lines.append(
        f"| mean | {figures['planner_alone_return']:.1f} | "
        f"{figures['with_correction_return']:.1f} |"
    )
    route, tension, damping = figures["params_route_tension_damping"]
    lines += [
        "",
        f"Better on {figures['missions_better']} of {len(alone)} held-out missions. The "
        f"correction found: route {route}, tension {tension}, damping {damping} (fractions "
        "of the planner's acceleration limit; `examples/train_correction.py` says what each "
        "does).",
    ]
    about = (
        "The training example (CMA-ES on four generated missions) against the planner alone: "
        "each held-out mission's return, the environment's reward summed over its episode."
    )
    _page("learning", "A learned correction", [command], "\n".join(lines), about, "python")


def link() -> None:
    """Generated missions flown over MAVLink against the simulated fleet and by run."""
    command = ["-m", "tetherlift.studies.link_parity"]
    done = subprocess.run([sys.executable, *command], cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"results: python {shlex.join(command)} failed:\n{done.stderr}")
    rows = [json.loads(line) for line in done.stdout.splitlines() if line.strip()]
    columns = ["fault", "seed", "UAVs", "outcome, run", "over MAVLink", "spread, run"]
    columns += ["over MAVLink", "lost, run", "over MAVLink"]
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for row in rows:
        run, over = row["run"], row["link"]

        def calls(lost: list[dict]) -> str:
            return (
                ", ".join(
                    f"UAV {c['uav']} ({c['cause']}, {c['detected_at_s']:.2f} s)" for c in lost
                )
                or "-"
            )

        cells = [row["fault"], row["seed"], row["n_uavs"], run["outcome"], over["outcome"]]
        cells += [run["tension_spread_final"], over["tension_spread_final"]]
        cells += [calls(row["run_lost"]), calls(row["link_lost"])]
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    about = (
        "Each generated mission flown by `tetherlift run` and by `tetherlift fly` against "
        "`tetherlift sitl` (lock-stepped on loopback, setpoints at 100 Hz through the "
        "vehicles' attitude loops): the outcome and the final true tension spread, "
        "(max - min) / mean over the cables still tied, judged on each side's truth, and the "
        "team's loss calls (over MAVLink on the flight's clock, which starts at the arming, "
        "2.0 s into the run's)."
    )
    _page("link", "Over MAVLink and in simulation", [command], "\n".join(lines), about, "python")


WRITERS = {
    "builtins": builtins,
    "compare": compare,
    "faults": faults,
    "random": random,
    "wind": wind,
    "rigid": rigid,
    "speed": speed,
    "learning": learning,
    "fig4": fig4,
    "experiment": experiment,
    "link": link,
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("names", nargs="*", help=f"pages: {', '.join(WRITERS)} (default all)")
    names = parser.parse_args().names or list(WRITERS)
    unknown = sorted(set(names) - set(WRITERS))
    if unknown:
        parser.error(f"no page {unknown[0]!r} (pages: {', '.join(WRITERS)})")
    PAGES.mkdir(parents=True, exist_ok=True)
    for name in names:
        WRITERS[name]()


if __name__ == "__main__":
    main()

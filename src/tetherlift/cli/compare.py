"""``tetherlift compare SCENARIO... [--planners A,B] [--controllers C] [--random N]``.

Flies every scenario (files, built-in names, and ``--random N`` missions of the generator,
seeds 0 to N - 1) under every planner and controller kind given, prints the Markdown table
and writes ``compare.csv``, ``compare.md`` and ``compare.png`` (see
:mod:`tetherlift.studies.compare`).
"""

from __future__ import annotations

from pathlib import Path

from tetherlift.errors import ConfigError
from tetherlift.outputs import OutputLock
from tetherlift.scenarios.config import load_scenario
from tetherlift.scenarios.generate import random_scenario
from tetherlift.studies.compare import compare, markdown_table, summary_table, write_compare


def _kinds(text: str, option: str) -> list[str]:
    kinds = [k.strip() for k in text.split(",") if k.strip()]
    if not kinds:
        raise ConfigError(f"{option}: give at least one kind")
    return kinds


def run(
    scenario_refs: list[str],
    planners: str,
    controllers: str,
    random_count: int,
    out_dir: str,
    jobs: int,
) -> int:
    """Fly the comparison and write it. Returns the exit code (0)."""
    if jobs < 1:
        raise ConfigError(f"--jobs: must be >= 1, got {jobs}")
    if random_count < 0:
        raise ConfigError(f"--random: must be >= 0, got {random_count}")
    scenarios = [load_scenario(ref) for ref in scenario_refs]
    scenarios += [random_scenario(seed) for seed in range(random_count)]
    if not scenarios:
        raise ConfigError("scenario: give at least one scenario or --random N")
    with OutputLock(Path(out_dir)):
        rows = compare(
            scenarios, _kinds(planners, "--planners"), _kinds(controllers, "--controllers"), jobs
        )
        paths = write_compare(rows, Path(out_dir))
    print(markdown_table(rows))
    print(summary_table(rows), end="")
    print(f"results in {', '.join(str(p) for p in paths)}")
    return 0

"""Parameter sweeps: one scenario flown over the grid of values given for some of its fields.

A sweep axis is a dotted field path and its values, e.g. ``planner.c=0.3,0.5,0.7`` or
``payload.mass=2,6,10``; list entries take an index (``cables.lengths.2=8,9``). Every
combination is validated as a scenario of its own (errors name the axis and the field), then
flown with :func:`~tetherlift.scenarios.mission.fly`, in parallel processes if asked.
"""

from __future__ import annotations

import itertools
from concurrent.futures import ProcessPoolExecutor

import yaml

from tetherlift.analysis.metrics import compute_metrics
from tetherlift.errors import ConfigError
from tetherlift.scenarios.config import Scenario, validate_scenario
from tetherlift.scenarios.mission import fly


def parse_axis(text: str) -> tuple[str, list]:
    """``"planner.c=0.3,0.5"`` -> ``("planner.c", [0.3, 0.5])`` (values read as YAML)."""
    key, sep, values = text.partition("=")
    if not sep or not key.strip() or not values.strip():
        raise ConfigError(f"--set {text!r}: expected FIELD=VALUE[,VALUE...]")
    try:
        parsed = [yaml.safe_load(v) for v in values.split(",")]
    except yaml.YAMLError:
        raise ConfigError(f"--set {text!r}: a value is not valid YAML") from None
    return key.strip(), parsed


def _assign(data: dict, path: str, value) -> None:
    parts = path.split(".")
    node = data
    for depth, part in enumerate(parts):
        last = depth == len(parts) - 1
        where = ".".join(parts[: depth + 1])
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise ConfigError(f"--set {path}: {where}: no such list entry")
            index = int(part)
            if last:
                node[index] = value
            else:
                node = node[index]
        elif isinstance(node, dict):
            if last:
                node[part] = value
            else:
                if node.get(part) is None:
                    node[part] = {}
                node = node[part]
        else:
            raise ConfigError(f"--set {path}: {where}: not a mapping or a list")


def sweep_scenarios(base: Scenario, axes: list[tuple[str, list]]) -> list[tuple[dict, Scenario]]:
    """Every combination of the axes' values as ``(values by path, scenario)``, validated."""
    grid = []
    for combo in itertools.product(*(values for _, values in axes)):
        data = base.model_dump(mode="json")  # tuples as lists, so their items can be set
        chosen = {}
        for (path, _), value in zip(axes, combo, strict=True):
            _assign(data, path, value)
            chosen[path] = value
        label = ", ".join(f"{k}={v}" for k, v in chosen.items())
        data["name"] = f"{base.name}[{label}]"
        grid.append((chosen, validate_scenario(data, f"sweep point {label}")))
    return grid


def fly_point(scenario: Scenario) -> dict:
    """Fly one sweep point and return its metrics (``completed`` False if it diverged)."""
    flight = fly(scenario)
    if len(flight.log.time) == 0:
        return {"completed": False, "diverged": str(flight.diverged)}
    metrics = compute_metrics(flight.log, scenario, flight.wall_time_s, flight.waypoints)
    metrics["completed"] = flight.diverged is None
    if flight.diverged is not None:
        metrics["diverged"] = str(flight.diverged)
    return metrics


def fly_many(scenarios: list[Scenario], jobs: int = 1) -> list[dict]:
    """The metrics of each scenario (:func:`fly_point`), in ``jobs`` processes."""
    if jobs > 1 and len(scenarios) > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            return list(pool.map(fly_point, scenarios))
    return [fly_point(s) for s in scenarios]


def run_sweep(base: Scenario, axes: list[tuple[str, list]], jobs: int = 1) -> list[dict]:
    """One row per sweep point: the values it set, then its metrics."""
    grid = sweep_scenarios(base, axes)
    results = fly_many([scenario for _, scenario in grid], jobs)
    return [{**chosen, **metrics} for (chosen, _), metrics in zip(grid, results, strict=True)]

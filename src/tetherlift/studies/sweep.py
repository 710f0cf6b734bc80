"""Parameter sweeps: one scenario flown over the grid of values given for some of its fields.

A sweep axis is a dotted field path and its values, e.g. ``planner.c=0.3,0.5,0.7`` or
``payload.mass=2,6,10``; list entries take an index (``cables.lengths.2=8,9``). Every
combination is validated as a scenario of its own (errors name the axis and the field), then
flown by :mod:`tetherlift.studies.engine` (here, or on Dask with more than one job).
"""

from __future__ import annotations

import itertools

import yaml

from tetherlift.errors import ConfigError
from tetherlift.scenarios.config import Scenario, validate_scenario
from tetherlift.studies.engine import fly_many


def _split_values(text: str) -> list[str]:
    """Split on the commas outside brackets: ``1,[0,30,6]`` -> ``["1", "[0,30,6]"]``."""
    parts, depth, start = [], 0, 0
    for k, ch in enumerate(text):
        depth += ch in "[{"
        depth -= ch in "]}"
        if ch == "," and depth == 0:
            parts.append(text[start:k])
            start = k + 1
    parts.append(text[start:])
    return parts


def parse_axis(text: str) -> tuple[str, list]:
    """``"planner.c=0.3,0.5"`` -> ``("planner.c", [0.3, 0.5])``; values are read as YAML, a
    bracketed value is one value (``target=[0,30,6],[0,40,6]``)."""
    key, sep, values = text.partition("=")
    if not sep or not key.strip() or not values.strip():
        raise ConfigError(f"--set {text!r}: expected FIELD=VALUE[,VALUE...]")
    try:
        parsed = [yaml.safe_load(v) for v in _split_values(values)]
    except yaml.YAMLError:
        raise ConfigError(f"--set {text!r}: a value is not valid YAML") from None
    return key.strip(), parsed


def apply_settings(scenario: Scenario, settings: list[str]) -> Scenario:
    """``scenario`` with each ``FIELD=VALUE`` of ``settings`` set (one value each),
    validated again."""
    data = scenario.model_dump(mode="json", exclude_unset=True)
    for text in settings:
        path, values = parse_axis(text)
        if len(values) != 1:
            raise ConfigError(f"--set {text!r}: give one value (a sweep takes several)")
        assign_field(data, path, values[0])
    return validate_scenario(data, "--set")


def assign_field(data: dict, path: str, value) -> None:
    """Set the field at the dotted ``path`` (list items by index) of a scenario mapping."""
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
            assign_field(data, path, value)
            chosen[path] = value
        label = ", ".join(f"{k}={v}" for k, v in chosen.items())
        data["name"] = f"{base.name}[{label}]"
        grid.append((chosen, validate_scenario(data, f"sweep point {label}")))
    return grid


def run_sweep(
    base: Scenario, axes: list[tuple[str, list]], jobs: int = 1, scheduler: str | None = None
) -> list[dict]:
    """One row per sweep point: the values it set, then its metrics (flown by
    :mod:`tetherlift.studies.engine`)."""
    grid = sweep_scenarios(base, axes)
    results = fly_many([scenario for _, scenario in grid], jobs, scheduler)
    return [{**chosen, **metrics} for (chosen, _), metrics in zip(grid, results, strict=True)]

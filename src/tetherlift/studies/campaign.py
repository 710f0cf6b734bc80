"""Monte Carlo campaigns: many missions from one file, each written the moment it lands.

A campaign is a YAML mapping (:class:`CampaignSpec`): either ``missions`` random missions of
the generator (:mod:`tetherlift.scenarios.generate`, over the ``classes``, ``layouts`` and
``faults`` given, cycled in that order) or a ``base`` scenario with ``missions`` random
``draws`` of some of its fields (uniform in ``[low, high]``), optionally crossed with
``grid`` axes (``field: [values]``), and a ``seed``: the same file gives the same missions
and the same metrics.

Output (``out``): each finished mission writes ``missions/ID/metrics.json`` and
``missions/ID/scenario.yaml`` (to replay it with ``tetherlift run``), and one row of the
campaign table, ``table/ID.parquet`` (the mission's settings and its scalar metrics, timings
left out so that a table does not depend on the machine). A mission counts as done once its
``metrics.json`` exists (written last, atomically): a campaign killed at any moment keeps
every finished mission, and the same command run again skips them and flies the rest. At the
end the rows are gathered, in mission order, into ``campaign.parquet``.
"""

from __future__ import annotations

import itertools
import json
import os
import time
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from tetherlift.analysis.metrics import mission_succeeded
from tetherlift.errors import ConfigError
from tetherlift.scenarios.config import Scenario, load_scenario, validate_scenario
from tetherlift.scenarios.generate import CLASSES, FAULTS, LAYOUTS, random_scenario
from tetherlift.scenarios.parts import Name
from tetherlift.scenarios.yamlfile import read_yaml
from tetherlift.studies.engine import run_missions
from tetherlift.studies.sweep import assign_field

TIMINGS = ("wall_time_s", "real_time_factor")  # machine-dependent: kept out of the table
MAX_MISSIONS = 1_000_000


class CampaignSpec(BaseModel):
    """One campaign file (see the module docstring)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: Name
    seed: Annotated[int, Field(ge=0, lt=2**63)] = 0
    base: str | None = None
    missions: Annotated[int, Field(ge=0, le=MAX_MISSIONS)] = 0
    classes: list[Literal["lab", "field", "heavy"]] = list(CLASSES)
    layouts: list[Literal["clear", "slim", "cup", "traffic"]] = list(LAYOUTS)
    faults: list[Literal[FAULTS]] = ["none"]
    draws: dict[str, tuple[float, float]] = {}
    grid: dict[str, list] = {}

    @model_validator(mode="after")
    def _something_to_fly(self) -> CampaignSpec:
        if self.base is None and self.missions == 0:
            raise ValueError("missions: give a number of random missions, or a base scenario")
        if self.base is None and self.draws:
            raise ValueError("draws: need a base scenario to draw its fields")
        if not self.classes or not self.layouts or not self.faults:
            raise ValueError("classes, layouts, faults: give at least one of each")
        for field, (low, high) in self.draws.items():
            if not (np.isfinite(low) and np.isfinite(high) and low <= high):
                raise ValueError(f"draws.{field}: need finite low <= high, got [{low}, {high}]")
        for field, values in self.grid.items():
            if not values:
                raise ValueError(f"grid.{field}: give at least one value")
        return self


def load_campaign(path: str | Path) -> CampaignSpec:
    """A campaign file, validated; a ConfigError names the field."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"campaign: no file {str(path)!r}")
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise ConfigError(f"{path.name}: expected a mapping of fields")
    try:
        return CampaignSpec.model_validate(data)
    except ValidationError as err:
        first = err.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        message = first["msg"].removeprefix("Value error, ")
        raise ConfigError(f"{path.name}: {where}: {message}") from None


def campaign_missions(spec: CampaignSpec) -> list[tuple[str, dict, Scenario]]:
    """Every mission of the campaign as ``(id, settings, scenario)``, in order."""
    bases: list[tuple[dict, Scenario]] = []
    if spec.base is None:
        for k in range(spec.missions):
            team = spec.classes[k % len(spec.classes)]
            layout = spec.layouts[(k // len(spec.classes)) % len(spec.layouts)]
            cycle = len(spec.classes) * len(spec.layouts)
            fault = spec.faults[(k // cycle) % len(spec.faults)]
            seed = int(np.random.default_rng([spec.seed, k]).integers(2**31))
            settings = {"class": team, "layout": layout, "fault": fault, "generator_seed": seed}
            bases.append((settings, random_scenario(seed, team, layout, fault)))
    else:
        base = load_scenario(spec.base)
        for k in range(max(spec.missions, 1)):
            rng = np.random.default_rng([spec.seed, k])
            settings = {f: float(rng.uniform(lo, hi)) for f, (lo, hi) in spec.draws.items()}
            bases.append((settings, _with(base, settings, f"{spec.name} draw {k}")))
    axes = list(spec.grid.items())
    missions = []
    for k, (settings, scenario) in enumerate(bases):
        for g, combo in enumerate(itertools.product(*(values for _, values in axes))):
            point = dict(zip((f for f, _ in axes), combo, strict=True))
            label = f"{k:06d}" + (f"-{g:04d}" if axes else "")
            flown = _with(scenario, point, f"{spec.name} mission {label}") if point else scenario
            missions.append((label, {**settings, **point}, flown))
    return missions


def _with(scenario: Scenario, values: dict, source: str) -> Scenario:
    data = scenario.model_dump(mode="json", exclude_unset=True)
    for field, value in values.items():
        assign_field(data, field, value)
    return validate_scenario(data, source)


def _atomic_write(path: Path, write) -> None:
    temporary = path.with_name(path.name + ".part")
    write(temporary)
    os.replace(temporary, path)


def _row(label: str, settings: dict, metrics: dict) -> dict:
    row = {"mission": label, **{f"set.{k}": v for k, v in settings.items()}}
    for key, value in metrics.items():
        if key in TIMINGS:
            continue
        if isinstance(value, dict):
            row.update({f"{key}.{k}": v for k, v in value.items()})
        elif value is None or isinstance(value, bool | int | float | str):
            row[key] = value
    return row


def _save(out: Path, label: str, settings: dict, scenario: Scenario, metrics: dict) -> None:
    folder = out / "missions" / label
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "scenario.yaml").write_text(
        yaml.safe_dump(scenario.model_dump(mode="json", exclude_unset=True), sort_keys=False)
    )
    table = pa.Table.from_pylist([_row(label, settings, metrics)])
    _atomic_write(out / "table" / f"{label}.parquet", lambda p: pq.write_table(table, p))
    text = json.dumps({"mission": label, "settings": settings, **metrics}, indent=2) + "\n"
    _atomic_write(folder / "metrics.json", lambda p: p.write_text(text))


def finished(out: Path) -> set[str]:
    """The missions already written in ``out``."""
    return {p.parent.name for p in (out / "missions").glob("*/metrics.json")}


def gather(out: Path) -> pa.Table:
    """Every finished row, in mission order, as one table (``campaign.parquet``)."""
    parts = sorted((out / "table").glob("*.parquet"))
    rows = [r for p in parts for r in pq.read_table(p).to_pylist()]
    return pa.Table.from_pylist(rows)


def run_campaign(
    spec: CampaignSpec,
    out: Path,
    jobs: int = 1,
    scheduler: str | None = None,
    progress: bool = True,
) -> dict:
    """Fly the campaign's missions not yet in ``out``, writing each as it lands; returns a
    summary (missions, flown now, failures, seconds)."""
    missions = campaign_missions(spec)
    try:
        (out / "table").mkdir(parents=True, exist_ok=True)
        (out / "missions").mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ConfigError(f"--out: cannot write {str(out)!r}: {err.strerror}") from None
    done = finished(out)
    todo = [m for m in missions if m[0] not in done]
    bar = _progress(len(missions), len(missions) - len(todo)) if progress else None
    failures = 0
    t0 = time.perf_counter()

    def land(index: int, metrics: dict) -> None:
        nonlocal failures
        label, settings, scenario = todo[index]
        _save(out, label, settings, scenario, metrics)
        failures += not mission_succeeded(metrics)
        if bar is not None:
            bar.set_description("flying")
            bar.set_postfix(failures=failures)
            bar.update(1)

    try:
        run_missions([scenario for _, _, scenario in todo], land, jobs, scheduler)
    finally:
        if bar is not None:
            bar.close()
    pq.write_table(gather(out), out / "campaign.parquet")
    summary = {
        "campaign": spec.name,
        "missions": len(missions),
        "flown_now": len(todo),
        "failures_now": failures,
        "seconds": time.perf_counter() - t0,
    }
    (out / "campaign.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def _progress(total: int, initial: int):
    from tqdm import tqdm

    bar = tqdm(total=total, initial=initial, unit="mission", desc="compiling / starting")
    bar.set_postfix(failures=0)
    return bar

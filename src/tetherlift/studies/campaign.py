"""Monte Carlo campaigns: many missions from one file, each written the moment it lands.

A campaign is a YAML mapping (:class:`CampaignSpec`): either ``missions`` random missions of
the generator (:mod:`tetherlift.scenarios.generate`, over the ``classes``, ``layouts``,
``faults`` and ``payloads`` (``point``, ``rigid``) given, cycled in that order) or a ``base``
scenario with ``missions`` random ``draws`` of some of its fields (uniform in
``[low, high]``), optionally crossed with ``grid`` axes (``field: [values]``), and a
``seed``: the same file gives the same missions and the same metrics.

Output (``out``): each finished mission writes ``missions/ID/metrics.json`` and
``missions/ID/scenario.yaml`` (to replay it with ``tetherlift run``), one row of the
campaign table, ``table/ID.parquet`` (the mission's settings and its scalar metrics, timings
left out so that a table does not depend on the machine), and last its manifest,
``missions/ID/done.json``: the SHA-256 of those three files, the campaign's key and the
mission's own. Every file is written atomically. A mission counts as done only when its
manifest reads back and its three files still match it: a campaign killed at any moment
keeps every finished mission, and the same command run again flies the rest, and again any
mission whose files were truncated, deleted or written by another campaign.

The campaign's key is a hash of its definition (the file's fields) and of the package's
version, kept in ``campaign.json``: a folder holding another campaign's missions (its seed
changed, say) is refused, in one line, instead of being mixed in.

A mission that raises, or whose worker dies, is recorded as failed with its ``error`` and
the campaign goes on. At the end the rows are gathered, in mission order, into
``campaign.parquet``. One campaign writes into a folder at a time
(:class:`~tetherlift.outputs.OutputLock`).
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import time
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

import tetherlift
from tetherlift.analysis.metrics import mission_succeeded
from tetherlift.errors import ConfigError
from tetherlift.outputs import OutputLock, atomic_path, owned_dir, write_text_atomic
from tetherlift.scenarios.config import (
    Scenario,
    describe_errors,
    load_scenario,
    validate_scenario,
)
from tetherlift.scenarios.generate import CLASSES, FAULTS, LAYOUTS, PAYLOADS, random_scenario
from tetherlift.scenarios.parts import Name
from tetherlift.scenarios.yamlfile import read_yaml, scenario_yaml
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
    payloads: list[Literal[PAYLOADS]] = ["point"]
    draws: dict[str, tuple[float, float]] = {}
    grid: dict[str, list] = {}

    @model_validator(mode="after")
    def _something_to_fly(self) -> CampaignSpec:
        if self.base is None and self.missions == 0:
            raise ValueError("missions: give a number of random missions, or a base scenario")
        if self.base is None and self.draws:
            raise ValueError("draws: need a base scenario to draw its fields")
        if not self.classes or not self.layouts or not self.faults or not self.payloads:
            raise ValueError("classes, layouts, faults, payloads: give at least one of each")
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
        raise ConfigError(f"{path.name}: {describe_errors(err, CampaignSpec)}") from None


def campaign_missions(spec: CampaignSpec) -> list[tuple[str, dict, Scenario]]:
    """Every mission of the campaign as ``(id, settings, scenario)``, in order."""
    bases: list[tuple[dict, Scenario]] = []
    if spec.base is None:
        for k in range(spec.missions):
            team = spec.classes[k % len(spec.classes)]
            layout = spec.layouts[(k // len(spec.classes)) % len(spec.layouts)]
            cycle = len(spec.classes) * len(spec.layouts)
            fault = spec.faults[(k // cycle) % len(spec.faults)]
            cycle *= len(spec.faults)
            payload = spec.payloads[(k // cycle) % len(spec.payloads)]
            seed = int(np.random.default_rng([spec.seed, k]).integers(2**31))
            settings = {"class": team, "layout": layout, "fault": fault, "generator_seed": seed}
            if len(spec.payloads) > 1 or payload != "point":
                settings["payload"] = payload
            scenario = random_scenario(seed, team, layout, fault, payload=payload)
            bases.append((settings, scenario))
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


def _key(value) -> str:
    """A short hash of a JSON-ready value (mappings in sorted order)."""
    return hashlib.sha256(json.dumps(value, sort_keys=True).encode()).hexdigest()[:16]


def campaign_key(spec: CampaignSpec) -> str:
    """A hash of the campaign's definition and the package's version."""
    return _key([spec.model_dump(mode="json"), tetherlift.__version__])


def mission_key(scenario: Scenario) -> str:
    """A hash of what one mission flies."""
    return _key(scenario.model_dump(mode="json"))


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _mission_files(out: Path, label: str) -> dict[str, Path]:
    folder = out / "missions" / label
    return {
        "scenario.yaml": folder / "scenario.yaml",
        "metrics.json": folder / "metrics.json",
        "table": out / "table" / f"{label}.parquet",
    }


def _save(out: Path, label: str, settings: dict, scenario: Scenario, metrics: dict, key: str):
    folder = owned_dir(out / "missions" / label)
    files = _mission_files(out, label)
    with contextlib.suppress(FileNotFoundError):
        (folder / "done.json").unlink()  # not done until the manifest below is written
    write_text_atomic(files["scenario.yaml"], scenario_yaml(scenario))
    table = pa.Table.from_pylist([_row(label, settings, metrics)])
    with atomic_path(files["table"]) as temporary:
        pq.write_table(table, temporary)
    text = json.dumps({"mission": label, "settings": settings, **metrics}, indent=2) + "\n"
    write_text_atomic(files["metrics.json"], text)
    manifest = {
        "campaign": key,
        "mission": mission_key(scenario),
        "sha256": {name: _digest(path) for name, path in files.items()},
    }
    write_text_atomic(folder / "done.json", json.dumps(manifest, indent=2) + "\n")


def _is_done(out: Path, label: str, key: str, scenario: Scenario) -> bool:
    """Whether the mission's manifest reads back, is this campaign's and this mission's,
    and its files still match it."""
    try:
        manifest = json.loads((out / "missions" / label / "done.json").read_text())
        if manifest["campaign"] != key or manifest["mission"] != mission_key(scenario):
            return False
        files = _mission_files(out, label)
        return all(_digest(files[name]) == manifest["sha256"][name] for name in files)
    except (OSError, ValueError, KeyError, TypeError):
        return False


def finished(out: Path) -> set[str]:
    """The missions in ``out`` whose manifest was written (:func:`run_campaign` checks each
    against its files, its campaign and its scenario before it counts it done)."""
    return {p.parent.name for p in (out / "missions").glob("*/done.json")}


def gather(out: Path, labels: list[str]) -> pa.Table:
    """The rows of the missions ``labels``, in that order, as one table
    (``campaign.parquet``; a column some rows lack, an ``error`` say, is null in them)."""
    tables = [pq.read_table(out / "table" / f"{label}.parquet") for label in labels]
    if not tables:
        return pa.table({})
    return pa.concat_tables(tables, promote_options="permissive")


def _check_owner(out: Path, key: str) -> None:
    """Refuse a folder that holds another campaign (its key in ``campaign.json``)."""
    try:
        held = json.loads((out / "campaign.json").read_text())
    except FileNotFoundError:
        return
    except (OSError, ValueError):
        held = {}
    if held.get("key") != key:
        other = held.get("campaign", "?")
        raise ConfigError(
            f"--out: {str(out)!r} holds the missions of another campaign ({other!r}, key "
            f"{held.get('key', 'unreadable')}; this file's is {key}: its fields or the package "
            "version differ); write elsewhere or delete that folder"
        )


def run_campaign(
    spec: CampaignSpec,
    out: Path,
    jobs: int = 1,
    scheduler: str | None = None,
    progress: bool = True,
) -> dict:
    """Fly the campaign's missions not yet done in ``out`` (see the module docstring),
    writing each as it lands; returns a summary (missions, flown now, of which found damaged
    or foreign, failures, seconds)."""
    missions = campaign_missions(spec)
    key = campaign_key(spec)
    with OutputLock(out):
        _check_owner(out, key)
        owned_dir(out / "table")
        owned_dir(out / "missions")
        header = {"campaign": spec.name, "key": key, "version": tetherlift.__version__}
        write_text_atomic(out / "campaign.json", json.dumps(header, indent=2) + "\n")
        written = finished(out)
        todo = [m for m in missions if not _is_done(out, m[0], key, m[2])]
        redone = sum(m[0] in written for m in todo)
        summary = _fly(spec, out, key, missions, todo, jobs, scheduler, progress)
        summary["redone_now"] = redone
        write_text_atomic(out / "campaign.json", json.dumps({**header, **summary}, indent=2) + "\n")
    return summary


def _fly(spec, out: Path, key: str, missions, todo, jobs, scheduler, progress) -> dict:
    bar = _progress(len(missions), len(missions) - len(todo)) if progress else None
    failures = 0
    t0 = time.perf_counter()

    def land(index: int, metrics: dict) -> None:
        nonlocal failures
        label, settings, scenario = todo[index]
        _save(out, label, settings, scenario, metrics, key)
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
    with atomic_path(out / "campaign.parquet") as temporary:
        pq.write_table(gather(out, [m[0] for m in missions]), temporary)
    return {
        "campaign": spec.name,
        "missions": len(missions),
        "flown_now": len(todo),
        "failures_now": failures,
        "seconds": time.perf_counter() - t0,
    }


def _progress(total: int, initial: int):
    from tqdm import tqdm

    bar = tqdm(total=total, initial=initial, unit="mission", desc="compiling / starting")
    bar.set_postfix(failures=0)
    return bar

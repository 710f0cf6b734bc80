"""Scenario files: the schema, validated with pydantic, and loading from YAML.

A scenario is one YAML mapping. These fields are fixed (SI units): ``name``, ``duration``
(s), ``uav.mass`` (kg, every UAV), ``uavs`` (initial positions, m), ``payload.mass`` (kg),
``payload.position`` (m), ``cables.lengths`` (m), ``obstacles`` (each ``center`` [x, y] m,
``radius`` m, optional ``velocity`` [vx, vy] m/s), ``target`` [x, y, z] m (or ``targets``, a
list of waypoints flown in order, the last one the target), and the optional ``ground``.
The rest have defaults: the UAV airframe, the cable model, the take-off (or a
``hold`` of the start formation) before the planner starts, the ``planner`` and the
``controller`` (each a ``kind`` and its fields, see :mod:`tetherlift.scenarios.kinds`),
motion-capture noise (``sensors``), the arrival tolerance and the logging rate.

Errors name the field (``obstacles[2].radius``) and the reason, as one
:class:`~tetherlift.errors.ConfigError`. The parts (airframe, payload, cables, ...) are in
:mod:`tetherlift.scenarios.parts`.
"""

from __future__ import annotations

import difflib
import math
import re
import typing
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import (
    BaseModel,
    Discriminator,
    Field,
    Strict,
    Tag,
    ValidationError,
    model_validator,
)
from scipy.spatial import cKDTree

from tetherlift.errors import ConfigError
from tetherlift.scenarios.kinds import (
    CONTROLLER_KINDS,
    KIND_TAGS,
    PLANNER_KINDS,
    PLUGIN_TAG,
    ControllerSpec,
    PlannerSpec,
    SmcSpec,
    TensionBalanceSpec,
)
from tetherlift.scenarios.parts import (
    DEFAULT_SENSOR_KIND,
    SENSOR_KINDS,
    CableSpec,
    EstimationSpec,
    FaultSpec,
    GroundSpec,
    Name,
    NonNegative,
    ObstacleSpec,
    PayloadSpec,
    Positive,
    SensorSpec,
    StrictModel,
    TakeoffSpec,
    UavSpec,
    Vec3,
    WindSpec,
    default_sensors,
)
from tetherlift.scenarios.plugin_code import allow_code as allow_code_in
from tetherlift.scenarios.yamlfile import read_yaml
from tetherlift.sim.params import check_mass_ratio
from tetherlift.vehicles import GRAVITY_M_S2, UavTeam

BUILTIN_DIR = Path(__file__).parent / "builtin"

MAX_STEPS = 10**9  # simulated steps of one mission
MAX_LOG_BYTES = 4 * 2**30  # the log of one mission
LOG_BYTES_PER_UAV = 8 * 45  # about 45 logged numbers per UAV and sample
LOG_UAV_SAMPLES_PER_S = 8000  # the default log's budget: UAV-samples per simulated second


class Scenario(StrictModel):
    """One mission: team, payload, cables, obstacles, target, and how to fly it."""

    name: Name
    description: str = ""
    duration: Positive
    dt: Annotated[float, Strict(), Field(ge=1e-5, le=0.05, allow_inf_nan=False)] = 1e-3
    uav: Annotated[  # one airframe for all, or a list of one per UAV
        Annotated[UavSpec, Tag("all")] | Annotated[list[UavSpec], Tag("per-uav")],
        Discriminator(lambda v: "per-uav" if isinstance(v, list) else "all"),
    ]
    uavs: Annotated[list[Vec3], Field(max_length=4096)]
    payload: PayloadSpec
    cables: CableSpec
    obstacles: list[ObstacleSpec] = []  # noqa: RUF012 (pydantic copies defaults)
    target: Vec3 | None = None
    # instead of target: waypoints flown in order, the last one the target
    targets: list[Vec3] = []  # noqa: RUF012 (pydantic copies defaults)
    target_tolerance: Positive = 0.5  # m, the centroid must settle within this of the target
    settle_speed: Positive = 0.05  # m/s, ... moving slower than this
    ground: GroundSpec | None = None
    takeoff: TakeoffSpec | None = None
    hold: NonNegative = 0.0  # s, hold the start formation this long before the planner starts
    planner: PlannerSpec = TensionBalanceSpec()
    controller: ControllerSpec = SmcSpec()
    sensors: SensorSpec = Field(default_factory=default_sensors)
    estimation: EstimationSpec = EstimationSpec()
    faults: FaultSpec = FaultSpec()
    wind: WindSpec | None = None
    attitude_model: Literal["euler", "so3"] = "euler"  # the airframes' attitude dynamics
    # steps between logged samples; by default every 10 steps (100 Hz at dt = 1 ms) up to 80
    # UAVs, then fewer, so that a large team logs at most LOG_UAV_SAMPLES_PER_S
    log_every: Annotated[int, Strict(), Field(ge=1, le=MAX_STEPS)] | None = None

    @model_validator(mode="before")
    @classmethod
    def _renamed(cls, data):
        if not isinstance(data, dict):
            return data
        if "control" in data:
            raise ValueError("control: renamed to controller (kind: smc, with the same fields)")
        if isinstance(data.get("wind"), dict) and "payload_drag_n_s_m" in data["wind"]:
            raise ValueError("wind.payload_drag_n_s_m: moved to payload.drag_n_s_m")
        return data

    @model_validator(mode="after")
    def _one_cable_per_uav(self) -> Scenario:
        if len(self.uavs) < 3:
            raise ValueError(f"uavs: need at least 3 UAVs, got {len(self.uavs)}")
        if (self.target is None) == (not self.targets):
            raise ValueError(
                "target: give either target (one point) or targets (waypoints, the last one the "
                "target)"
            )
        if isinstance(self.uav, list) and len(self.uav) != len(self.uavs):
            raise ValueError(
                f"uav: {len(self.uav)} airframes for {len(self.uavs)} UAVs; give one for all "
                "or one per UAV"
            )
        if len(self.cables.lengths) != len(self.uavs):
            raise ValueError(
                f"cables.lengths: {len(self.cables.lengths)} cables for {len(self.uavs)} UAVs; "
                "need one per UAV"
            )
        attachments = self.payload.attachments
        if attachments is not None and len(attachments) != len(self.uavs):
            raise ValueError(
                f"payload.attachments: {len(attachments)} attachment points for "
                f"{len(self.uavs)} UAVs; need one per cable"
            )
        self._check_sizes()
        self._check_start()
        try:
            check_mass_ratio(self.airframe_array("mass"), self.payload.mass)
        except ConfigError as err:
            raise ValueError(str(err)) from None
        self.faults.check(len(self.uavs), self.duration)
        return self

    def _check_sizes(self) -> None:
        """Bounds on what a mission allocates and how long it runs."""
        steps = self.duration / self.dt
        if steps > MAX_STEPS:
            raise ValueError(
                f"duration: {self.duration:g} s at dt = {self.dt:g} s is {steps:.3g} steps; at "
                f"most {MAX_STEPS:.0e}"
            )
        if self.log_steps > steps:
            raise ValueError(
                f"log_every: {self.log_steps} steps between logged samples is longer than the "
                f"mission ({steps:.0f} steps of {self.dt:g} s); at most {steps:.0f}"
            )
        log_bytes = steps / self.log_steps * len(self.uavs) * LOG_BYTES_PER_UAV
        if log_bytes > MAX_LOG_BYTES:
            raise ValueError(
                f"log_every: logging every {self.log_steps} steps for {self.duration:g} s takes "
                f"{log_bytes / 2**30:.1f} GiB; at most {MAX_LOG_BYTES / 2**30:.0f} GiB (raise "
                "log_every)"
            )
        before = self.hold if self.takeoff is None else self.takeoff.duration + self.takeoff.hold
        if before >= self.duration:
            field = "hold" if self.takeoff is None else "takeoff"
            raise ValueError(
                f"{field}: the planner would start at {before:g} s, after the mission ends "
                f"(duration {self.duration:g} s)"
            )

    def _check_start(self) -> None:
        """No two UAVs start inside each other's bodies (the pairs near enough to touch are
        found with a k-d tree: a 4,096-UAV team has 8 million pairs)."""
        points = np.array(self.uavs, dtype=float)
        radius = self.airframe_array("body_radius")
        near = cKDTree(points).query_pairs(2.0 * float(radius.max()), output_type="ndarray")
        if not len(near):
            return
        i, j = near[:, 0], near[:, 1]
        contact = radius[i] + radius[j]
        gap = np.linalg.norm(points[i] - points[j], axis=1) - contact
        worst = int(np.argmin(gap))
        if gap[worst] < 0.0:
            a, b = int(i[worst]), int(j[worst])
            d, touch = gap[worst] + contact[worst], contact[worst]
            raise ValueError(
                f"uavs: uavs[{a}] and uavs[{b}] (UAVs {a + 1} and {b + 1}) start {d:.3g} m "
                f"apart, closer than their bodies allow ({touch:.3g} m, uav.body_radius)"
            )

    @property
    def airframes(self) -> list[UavSpec]:
        """One airframe per UAV."""
        return list(self.uav) if isinstance(self.uav, list) else [self.uav] * len(self.uavs)

    def airframe_array(self, name: str) -> np.ndarray:
        """A field of every UAV's airframe as an array, (n,) or (n, 3)."""
        return np.array([getattr(a, name) for a in self.airframes], dtype=float)

    def team(self) -> UavTeam:
        """The UAVs' own airframes (what the team knows of itself, and the simulator flies)."""
        mass = self.airframe_array("mass")
        return UavTeam.build(
            len(self.uavs),
            mass=mass,
            inertia=self.airframe_array("inertia"),
            body_radius=self.airframe_array("body_radius"),
            thrust_max=self.airframe_array("thrust_to_weight") * mass * GRAVITY_M_S2,
            torque_max=self.airframe_array("torque_max"),
        )

    @property
    def log_steps(self) -> int:
        """Steps between logged samples: ``log_every``, or its default for this team: every
        10 steps, or more for a team that would log over LOG_UAV_SAMPLES_PER_S (a 200-UAV
        team at dt = 1 ms: every 25 steps, 40 Hz), or whose whole log would outgrow
        MAX_LOG_BYTES (a long mission of thousands of UAVs): the default always fits."""
        if self.log_every is not None:
            return self.log_every
        n, steps = len(self.uavs), self.duration / self.dt
        rate = math.ceil(n / (LOG_UAV_SAMPLES_PER_S * self.dt))
        size = math.ceil(steps * n * LOG_BYTES_PER_UAV / MAX_LOG_BYTES)
        return max(10, rate, size)

    @property
    def goal(self) -> tuple[float, float, float]:
        """The transport target, m: ``target``, or the last of ``targets``."""
        return self.target if self.target is not None else self.targets[-1]

    @property
    def waypoints(self) -> list[tuple[float, float, float]]:
        """The waypoints flown before the target, m (all but the last of ``targets``)."""
        return list(self.targets[:-1])


def _field_path(loc: tuple) -> str:
    out = ""
    for k, part in enumerate(loc):
        if k > 0 and loc[k - 1] in ("planner", "controller") and part in KIND_TAGS:
            continue  # the kind pydantic chose, not a field
        if k > 0 and loc[k - 1] == "sensors" and part in SENSOR_KINDS:
            continue  # the kind of sensors, not a field
        if k > 0 and loc[k - 1] == "uav" and part in ("all", "per-uav"):
            continue  # the form of uav: pydantic chose, not a field
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


MAX_LISTED = 8  # errors listed in the one message; the rest are counted


def _models_in(annotation) -> list[type[BaseModel]]:
    """The pydantic models an annotation can hold (through unions, lists, Annotated)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in typing.get_args(annotation) for m in _models_in(arg)]


def known_fields(path: tuple, root: type[BaseModel] | None = None) -> list[str]:
    """The fields a ``root`` model (default a :class:`Scenario`) accepts at ``path`` (a
    pydantic error's location, without the unknown field itself)."""
    tags = {**PLANNER_KINDS, **CONTROLLER_KINDS, **SENSOR_KINDS}
    models: list[type[BaseModel]] = [Scenario if root is None else root]
    for part in path:
        if isinstance(part, int) or part in ("all", "per-uav"):
            continue
        if part in tags or part == PLUGIN_TAG:
            models = [m for m in models if m is tags.get(part)] or models
            continue
        models = [m for model in models for m in _models_in(_annotation(model, part))]
    return sorted({name for model in models for name in model.model_fields})


def _annotation(model: type[BaseModel], name: str):
    field = model.model_fields.get(name)
    return None if field is None else field.annotation


def _shown(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _describe(error: dict, root: type[BaseModel] | None) -> str:
    """One error as ``field: what is wrong (got the value)``; an unknown field with the one
    it may stand for, or the known ones (of ``root``, default a Scenario)."""
    where = _field_path(error["loc"])
    message = error["msg"].removeprefix("Value error, ")
    if error["type"] == "missing":
        message = "required field is missing"
    elif error["type"] == "extra_forbidden" and _other_sensor_kinds(error["loc"]):
        chosen = error["loc"][-2]
        owners = " or ".join(f"kind: {k}" for k in _other_sensor_kinds(error["loc"]))
        default = " (the default)" if chosen == DEFAULT_SENSOR_KIND else ""
        message = f"a field of sensors {owners}, not of kind {chosen}{default}: write {owners}"
    elif error["type"] == "extra_forbidden":
        name = str(error["loc"][-1])
        known = known_fields(error["loc"][:-1], root)
        close = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
        message = "unknown field" + (
            f" (did you mean {close[0]}?)" if close else f" (known: {', '.join(known)})"
        )
    elif error["type"] != "value_error" and "input" in error:
        message += f" (got {_shown(error['input'])})"  # our own checks name their values
    if where and message.startswith(f"{where}."):
        where = ""  # the message names the field itself (a gains check)
    named = re.match(r"([A-Za-z_]\w*): ", message)
    if where and named:  # a sub-model's check names its own field: join the paths
        where, message = f"{where}.{named[1]}", message[named.end() :]
    return f"{where}: {message}" if where else message


def _other_sensor_kinds(loc: tuple) -> list[str]:
    """The sensor kinds, other than the one chosen, that have the unknown field at ``loc``
    (``(..., "sensors", kind, field)``); none elsewhere."""
    if len(loc) < 3 or loc[-3] != "sensors" or loc[-2] not in SENSOR_KINDS:
        return []
    return [k for k, spec in SENSOR_KINDS.items() if k != loc[-2] and loc[-1] in spec.model_fields]


def validate_scenario(
    data, source: str = "scenario", allow_code: bool = False, folder: Path | None = None
) -> Scenario:
    """A :class:`Scenario` from a parsed mapping; a ConfigError lists what is wrong, unknown
    fields first (up to MAX_LISTED, then a count), each naming its field and the value.

    ``allow_code``: a planner or controller ``kind: "module:Class"`` may be imported (from
    the import path and ``folder``, a scenario file's own; see
    :mod:`tetherlift.scenarios.kinds`); without it such a kind is refused."""
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: expected a mapping of fields, got {type(data).__name__}")
    try:
        with allow_code_in(allow_code, folder):
            return Scenario.model_validate(data)
    except ValidationError as err:
        raise ConfigError(f"{source}: {describe_errors(err)}") from None


def describe_errors(err: ValidationError, root: type[BaseModel] | None = None) -> str:
    """Every error of ``err`` in one line: unknown fields first, up to MAX_LISTED, then a
    count (``root``: the model validated, default a Scenario)."""
    errors = sorted(err.errors(), key=lambda e: e["type"] != "extra_forbidden")
    listed = [_describe(e, root) for e in errors[:MAX_LISTED]]
    if len(errors) > MAX_LISTED:
        listed.append(f"and {len(errors) - MAX_LISTED} more")
    return "; ".join(listed)


def builtin_names() -> list[str]:
    """Names of the scenarios shipped with the package."""
    return sorted(p.stem for p in BUILTIN_DIR.glob("*.yaml"))


def load_scenario(name_or_path: str | Path, allow_code: bool = False) -> Scenario:
    """Load a scenario file, or a built-in scenario by name; ``allow_code``: a plug-in it
    names by ``module:Class`` may be imported, from the import path and the file's folder."""
    path = Path(name_or_path)
    if not path.is_file():
        builtin = BUILTIN_DIR / f"{name_or_path}.yaml"
        if not builtin.is_file():
            raise ConfigError(
                f"scenario: no file {str(name_or_path)!r} and no built-in scenario of that name "
                f"(built-ins: {', '.join(builtin_names())})"
            )
        path = builtin
    data = read_yaml(path)
    return validate_scenario(data, path.name, allow_code, path.resolve().parent)

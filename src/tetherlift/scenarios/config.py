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
:class:`~tetherlift.errors.ConfigError`.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Strict,
    Tag,
    ValidationError,
    model_validator,
)

from tetherlift.errors import ConfigError
from tetherlift.scenarios.kinds import (
    KIND_TAGS,
    ControllerSpec,
    PlannerSpec,
    SmcSpec,
    TensionBalanceSpec,
)
from tetherlift.scenarios.yamlfile import read_yaml
from tetherlift.sim.params import check_mass_ratio

BUILTIN_DIR = Path(__file__).parent / "builtin"

# Every number is strict (a boolean or a string is not one), finite, and within magnitudes
# that no mission needs to exceed and that keep every computation from overflowing.
LIMIT = 1e6  # the largest coordinate (m), duration (s) or other magnitude a field may take
Positive = Annotated[float, Strict(), Field(gt=0.0, le=LIMIT, allow_inf_nan=False)]
NonNegative = Annotated[float, Strict(), Field(ge=0.0, le=LIMIT, allow_inf_nan=False)]
Finite = Annotated[float, Strict(), Field(ge=-LIMIT, le=LIMIT, allow_inf_nan=False)]
Vec2 = tuple[Finite, Finite]
Vec3 = tuple[Finite, Finite, Finite]
MAX_STEPS = 10**9  # simulated steps of one mission
MAX_LOG_BYTES = 4 * 2**30  # the log of one mission
LOG_BYTES_PER_UAV = 8 * 40  # about 40 logged numbers per UAV and sample
LOG_UAV_SAMPLES_PER_S = 8000  # the default log's budget: UAV-samples per simulated second


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    @model_validator(mode="before")
    @classmethod
    def _empty_list_key(cls, data):
        """A list key left empty (``obstacles:`` with nothing after it, YAML's null) means an
        empty list, as a YAML user expects."""
        if not isinstance(data, dict):
            return data
        lists = {k for k, f in cls.model_fields.items() if isinstance(f.default, list)}
        return {k: v for k, v in data.items() if not (v is None and k in lists)}


class UavSpec(_Strict):
    """A UAV's airframe: ``uav:`` gives one for every UAV, or a list of one per UAV (a mixed
    team)."""

    mass: Positive
    inertia: tuple[Positive, Positive, Positive] = (0.08, 0.08, 0.14)
    body_radius: Positive = 0.3
    thrust_to_weight: Annotated[float, Field(gt=1.0, allow_inf_nan=False)] = 4.0
    torque_max: tuple[Positive, Positive, Positive] = (5.0, 5.0, 2.0)


class PayloadSpec(_Strict):
    mass: Positive
    position: Vec3 | None = None  # None: hanging at rest below the UAVs
    drag_n_s_m: NonNegative = 0.0  # linear air drag, force -drag (v - wind)


class CableSpec(_Strict):
    """The cables: one length per UAV; ``elastic`` cables are tension-only spring-dampers
    with ``stiffness_n_m`` and ``damping_n_s_m`` (one value for all, or one per cable)."""

    lengths: list[Positive]
    model: Literal["inextensible", "elastic"] = "inextensible"
    stiffness_n_m: Positive | list[Positive] | None = None  # elastic: default 2e4
    damping_n_s_m: NonNegative | list[NonNegative] | None = None  # elastic: default 50

    @model_validator(mode="after")
    def _elastic_only(self) -> CableSpec:
        for name in ("stiffness_n_m", "damping_n_s_m"):
            value = getattr(self, name)
            if value is None:
                continue
            if self.model != "elastic":
                raise ValueError(f"{name}: only elastic cables have it (model: elastic)")
            if isinstance(value, list) and len(value) != len(self.lengths):
                raise ValueError(f"{name}: {len(value)} values for {len(self.lengths)} cables")
        return self

    def elastic_parameters(self) -> dict:
        """Keyword arguments of :meth:`~tetherlift.sim.Cables.build` for the given values."""
        given = {"stiffness": self.stiffness_n_m, "damping": self.damping_n_s_m}
        return {k: v for k, v in given.items() if v is not None}


class ObstacleSpec(_Strict):
    """A vertical cylinder: its ``center`` at t = 0 moving at ``velocity``, or instead of a
    centre, ``waypoints`` (each ``[x, y]`` m) at ``times`` (s, increasing; it holds the first
    waypoint before the first time and moves on at ``velocity`` after the last)."""

    center: Vec2 | None = None
    radius: Positive
    velocity: Vec2 = (0.0, 0.0)
    waypoints: list[Vec2] = []
    times: list[NonNegative] = []

    @model_validator(mode="after")
    def _waypoint_times(self) -> ObstacleSpec:
        if (self.center is None) == (not self.waypoints):
            raise ValueError("center: give either center or waypoints (with times)")
        if len(self.times) != len(self.waypoints):
            raise ValueError(
                f"times: {len(self.times)} times for {len(self.waypoints)} waypoints; need one each"
            )
        if any(b <= a for a, b in zip(self.times, self.times[1:], strict=False)):
            raise ValueError("times: must increase")
        return self


class GroundSpec(_Strict):
    height: Finite = 0.0
    friction: NonNegative = 0.6


class TakeoffSpec(_Strict):
    """Climb from the start into a regular polygon before the planner takes over.

    The polygon is centred above the start positions' centroid at ``height`` m with sides of
    ``side`` m; each UAV keeps its angular order around the centroid. The climb takes
    ``duration`` s, then the team holds for ``hold`` s while the estimates settle.
    """

    height: Finite
    side: Positive
    duration: Positive = 6.0
    hold: NonNegative = 2.0


class UavLostSpec(_Strict):
    """UAV number ``uav`` (from 1) is lost at ``at_s``: its rotors stop, or its cable is
    released."""

    uav: Annotated[int, Strict(), Field(ge=1, le=4096)]
    at_s: NonNegative
    mode: Literal["rotors", "cable"] = "rotors"


class CableSnapSpec(_Strict):
    """Cable number ``cable`` (from 1, UAV i's is cable i) snaps at ``at_s``."""

    cable: Annotated[int, Strict(), Field(ge=1, le=4096)]
    at_s: NonNegative


class PayloadMassSpec(_Strict):
    """The payload's mass becomes ``mass`` (kg) at ``at_s`` (cargo picked up or dropped)."""

    at_s: NonNegative
    mass: Positive


class FaultSpec(_Strict):
    """What breaks or changes in flight (the simulator's truth; the team is not told)."""

    uav_lost: list[UavLostSpec] = []
    cable_snap: list[CableSnapSpec] = []
    payload_mass: list[PayloadMassSpec] = []


class WindSpec(_Strict):
    """A mean wind and first-order (Dryden) gusts, by linear drag on the UAVs and the payload
    (``uav_drag_n_s_m`` default: 0.1 N s/m per kg of airframe; the payload's is
    ``payload.drag_n_s_m``)."""

    mean_m_s: Vec3 = (0.0, 0.0, 0.0)
    gust_m_s: tuple[NonNegative, NonNegative, NonNegative] = (0.0, 0.0, 0.0)
    gust_time_s: NonNegative = 2.0
    uav_drag_n_s_m: NonNegative | None = None


class SensorSpec(_Strict):
    position_noise_m: NonNegative = 0.0
    velocity_noise_m_s: NonNegative = 0.0
    attitude_noise_rad: NonNegative = 0.0
    rate_noise_rad_s: NonNegative = 0.0
    delay_steps: Annotated[int, Strict(), Field(ge=0, le=100_000)] = 0
    dropout_rate: Annotated[float, Strict(), Field(ge=0.0, lt=1.0)] = 0.0
    outlier_rate: Annotated[float, Strict(), Field(ge=0.0, lt=1.0)] = 0.0
    outlier_m: NonNegative = 0.0
    seed: Annotated[int, Strict(), Field(ge=0, lt=2**32)] = 0


class Scenario(_Strict):
    """One mission: team, payload, cables, obstacles, target, and how to fly it."""

    name: str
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
    obstacles: list[ObstacleSpec] = []
    target: Vec3 | None = None
    targets: list[Vec3] = []  # instead of target: waypoints flown in order, the last the target
    target_tolerance: Positive = 0.5  # m, the centroid must settle within this of the target
    settle_speed: Positive = 0.05  # m/s, ... moving slower than this
    ground: GroundSpec | None = None
    takeoff: TakeoffSpec | None = None
    hold: NonNegative = 0.0  # s, hold the start formation this long before the planner starts
    planner: PlannerSpec = TensionBalanceSpec()
    controller: ControllerSpec = SmcSpec()
    sensors: SensorSpec = SensorSpec()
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
        self._check_sizes()
        self._check_start()
        try:
            check_mass_ratio(self.airframe_array("mass"), self.payload.mass)
        except ConfigError as err:
            raise ValueError(str(err)) from None
        for k, lost in enumerate(self.faults.uav_lost):
            if lost.uav > len(self.uavs):
                raise ValueError(f"faults.uav_lost[{k}].uav: no UAV {lost.uav} in {len(self.uavs)}")
        for k, snap in enumerate(self.faults.cable_snap):
            if snap.cable > len(self.uavs):
                raise ValueError(
                    f"faults.cable_snap[{k}].cable: no cable {snap.cable} in {len(self.uavs)}"
                )
        return self

    def _check_sizes(self) -> None:
        """Bounds on what a mission allocates and how long it runs."""
        steps = self.duration / self.dt
        if steps > MAX_STEPS:
            raise ValueError(
                f"duration: {self.duration:g} s at dt = {self.dt:g} s is {steps:.3g} steps; at "
                f"most {MAX_STEPS:.0e}"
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
        """No two UAVs start inside each other's bodies."""
        points = np.array(self.uavs, dtype=float)
        radius = self.airframe_array("body_radius")
        gap = np.linalg.norm(points[:, None] - points[None], axis=2)
        gap -= radius[:, None] + radius[None, :]
        gap[np.diag_indices(len(points))] = np.inf
        if gap.min() < 0.0:
            i, j = (int(k) for k in np.unravel_index(np.argmin(gap), gap.shape))
            d, contact = gap[i, j] + radius[i] + radius[j], radius[i] + radius[j]
            raise ValueError(
                f"uavs: uavs[{i}] and uavs[{j}] (UAVs {i + 1} and {j + 1}) start {d:.3g} m "
                f"apart, closer than their bodies allow ({contact:.3g} m, uav.body_radius)"
            )

    @property
    def airframes(self) -> list[UavSpec]:
        """One airframe per UAV."""
        return list(self.uav) if isinstance(self.uav, list) else [self.uav] * len(self.uavs)

    def airframe_array(self, name: str) -> np.ndarray:
        """A field of every UAV's airframe as an array, (n,) or (n, 3)."""
        return np.array([getattr(a, name) for a in self.airframes], dtype=float)

    @property
    def log_steps(self) -> int:
        """Steps between logged samples: ``log_every``, or its default for this team: every
        10 steps, or more for a team that would log over LOG_UAV_SAMPLES_PER_S (a 200-UAV
        team at dt = 1 ms: every 25 steps, 40 Hz)."""
        if self.log_every is not None:
            return self.log_every
        return max(10, math.ceil(len(self.uavs) / (LOG_UAV_SAMPLES_PER_S * self.dt)))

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
        if k > 0 and loc[k - 1] == "uav" and part in ("all", "per-uav"):
            continue  # the form of uav: pydantic chose, not a field
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def validate_scenario(data, source: str = "scenario") -> Scenario:
    """A :class:`Scenario` from a parsed mapping; a ConfigError names the first bad field."""
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: expected a mapping of fields, got {type(data).__name__}")
    try:
        return Scenario.model_validate(data)
    except ValidationError as err:
        first = err.errors()[0]
        where = _field_path(first["loc"])
        message = first["msg"].removeprefix("Value error, ")
        if first["type"] == "missing":
            message = "required field is missing"
        elif first["type"] == "extra_forbidden":
            message = "unknown field"
        extra = f" (and {err.error_count() - 1} more)" if err.error_count() > 1 else ""
        if where and message.startswith(f"{where}."):
            where = ""  # the message names the field itself (a gains check)
        named = re.match(r"([A-Za-z_]\w*): ", message)
        if where and named:  # a sub-model's check names its own field: join the paths
            where, message = f"{where}.{named[1]}", message[named.end() :]
        prefix = f"{source}: {where}: " if where else f"{source}: "
        raise ConfigError(f"{prefix}{message}{extra}") from None


def builtin_names() -> list[str]:
    """Names of the scenarios shipped with the package."""
    return sorted(p.stem for p in BUILTIN_DIR.glob("*.yaml"))


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load a scenario file, or a built-in scenario by name."""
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
    return validate_scenario(data, path.name)

"""The parts of a scenario file, each a strict pydantic model: the airframe, the payload,
the cables, the cylinders, the ground, the take-off, the faults, the wind and the motion
capture (:mod:`tetherlift.scenarios.config` puts them together into a scenario).

Every number is strict (a boolean or a string is not one), finite and within LIMIT.
"""

from __future__ import annotations

import re
from typing import Annotated, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Strict,
    Tag,
    model_validator,
)

from tetherlift import datasheets

# magnitudes that no mission needs to exceed and that keep every computation from overflowing
LIMIT = 1e6  # the largest coordinate (m), duration (s) or other magnitude a field may take
Positive = Annotated[float, Strict(), Field(gt=0.0, le=LIMIT, allow_inf_nan=False)]
NonNegative = Annotated[float, Strict(), Field(ge=0.0, le=LIMIT, allow_inf_nan=False)]
Finite = Annotated[float, Strict(), Field(ge=-LIMIT, le=LIMIT, allow_inf_nan=False)]
NAME_PATTERN = re.compile(r"[^./\\~\-\s][^/\\\x00-\x1f\x7f]{0,199}")


def _plain_name(value: str) -> str:
    if not NAME_PATTERN.fullmatch(value):
        raise ValueError(
            "a name, not a path: 1 to 200 characters, no '/', '\\' or control character, not "
            f"starting with '.', '-', '~' or a space (it names the output folder), got {value!r}"
        )
    return value


# a scenario's or a campaign's name: it names a folder under results/, so never a path
Name = Annotated[str, Strict(), AfterValidator(_plain_name)]
Vec2 = tuple[Finite, Finite]
Vec3 = tuple[Finite, Finite, Finite]


class StrictModel(BaseModel):
    """A part of a scenario: unknown fields refused, frozen."""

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


class UavSpec(StrictModel):
    """A UAV's airframe: ``uav:`` gives one for every UAV, or a list of one per UAV (a mixed
    team)."""

    mass: Positive
    inertia: tuple[Positive, Positive, Positive] = (0.08, 0.08, 0.14)
    body_radius: Positive = 0.3
    thrust_to_weight: Annotated[float, Field(gt=1.0, allow_inf_nan=False)] = 4.0
    torque_max: tuple[Positive, Positive, Positive] = (5.0, 5.0, 2.0)
    # endurance (tetherlift.analysis.endurance): None takes the default from the mass
    rotor_disc_area_m2: Positive | None = None  # all its rotors' discs together
    battery_wh: Positive | None = None
    figure_of_merit: Annotated[float, Field(gt=0.0, le=1.0, allow_inf_nan=False)] = 0.7


class PayloadSpec(StrictModel):
    """The payload: a point mass (``model: point``, the paper's) or a rigid body
    (``model: rigid``): a box of ``size`` [x, y, z] m about its centre of mass, each cable
    tied at its point of ``attachments`` ([x, y, z] m in the body frame, one per cable, in
    the UAVs' order), with ``inertia`` (three principal moments or a 3 x 3 matrix, kg m^2,
    body frame; default the solid box's), a start attitude ``euler`` (roll, pitch, yaw rad;
    default level) and an ``angular_drag_n_m_s``."""

    model: Literal["point", "rigid"] = "point"
    mass: Positive
    position: Vec3 | None = None  # None: hanging at rest below the UAVs (the centre of mass)
    drag_n_s_m: NonNegative = 0.0  # linear air drag, force -drag (v - wind)
    size: Vec3 | None = None
    attachments: list[Vec3] | None = None
    inertia: Vec3 | tuple[Vec3, Vec3, Vec3] | None = None
    euler: Vec3 | None = None
    angular_drag_n_m_s: NonNegative = 0.0

    @model_validator(mode="after")
    def _rigid_only(self) -> PayloadSpec:
        rigid_fields = ("size", "attachments", "inertia", "euler")
        if self.model == "point":
            for name in rigid_fields:
                if getattr(self, name) is not None:
                    raise ValueError(f"{name}: only a rigid payload has it (model: rigid)")
            if self.angular_drag_n_m_s:
                raise ValueError("angular_drag_n_m_s: only a rigid payload has it (model: rigid)")
            return self
        for name in ("size", "attachments"):
            if getattr(self, name) is None:
                raise ValueError(f"{name}: a rigid payload needs it")
        if any(v <= 0.0 for v in self.size):
            raise ValueError(f"size: every edge must be > 0 m, got {list(self.size)}")
        return self


class CableSpec(StrictModel):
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


class ObstacleSpec(StrictModel):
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


class GroundSpec(StrictModel):
    height: Finite = 0.0
    friction: NonNegative = 0.6


class TakeoffSpec(StrictModel):
    """Climb from the start into a regular polygon before the planner takes over.

    The polygon is centred above the start positions' centroid at ``height`` m with sides of
    ``side`` m; each UAV keeps its angular order around the centroid. The climb takes
    ``duration`` s, then the team holds for ``hold`` s while the estimates settle.
    """

    height: Finite
    side: Positive
    duration: Positive = 6.0
    hold: NonNegative = 2.0


class UavLostSpec(StrictModel):
    """UAV number ``uav`` (from 1) is lost at ``at_s``: its rotors stop, or its cable is
    released."""

    uav: Annotated[int, Strict(), Field(ge=1, le=4096)]
    at_s: NonNegative
    mode: Literal["rotors", "cable"] = "rotors"


class CableSnapSpec(StrictModel):
    """Cable number ``cable`` (from 1, UAV i's is cable i) snaps at ``at_s``."""

    cable: Annotated[int, Strict(), Field(ge=1, le=4096)]
    at_s: NonNegative


class PayloadMassSpec(StrictModel):
    """The payload's mass becomes ``mass`` (kg) at ``at_s`` (cargo picked up or dropped)."""

    at_s: NonNegative
    mass: Positive


class FaultSpec(StrictModel):
    """What breaks or changes in flight (the simulator's truth; the team is not told)."""

    uav_lost: list[UavLostSpec] = []
    cable_snap: list[CableSnapSpec] = []
    payload_mass: list[PayloadMassSpec] = []

    def check(self, n_uavs: int, duration: float) -> None:
        """Raise ValueError naming the entry unless every fault names a UAV or cable of the
        ``n_uavs``, happens before the mission's ``duration`` (s) ends, and loses a UAV once
        and releases a cable once (snapped, or let go by its UAV)."""
        for k, lost in enumerate(self.uav_lost):
            if lost.uav > n_uavs:
                raise ValueError(f"faults.uav_lost[{k}].uav: no UAV {lost.uav} in {n_uavs}")
        for k, snap in enumerate(self.cable_snap):
            if snap.cable > n_uavs:
                raise ValueError(f"faults.cable_snap[{k}].cable: no cable {snap.cable} in {n_uavs}")
        lost_at: dict[int, int] = {}
        released: dict[int, str] = {}
        for k, fault in enumerate(self.uav_lost):
            if fault.uav in lost_at:
                raise ValueError(
                    f"faults.uav_lost[{k}].uav: UAV {fault.uav} is lost already, in "
                    f"faults.uav_lost[{lost_at[fault.uav]}]; a UAV is lost once"
                )
            lost_at[fault.uav] = k
            if fault.mode == "cable":
                released[fault.uav] = f"faults.uav_lost[{k}]"
        for k, snap in enumerate(self.cable_snap):
            if snap.cable in released:
                raise ValueError(
                    f"faults.cable_snap[{k}].cable: cable {snap.cable} is released already, in "
                    f"{released[snap.cable]}; a cable is released once"
                )
            released[snap.cable] = f"faults.cable_snap[{k}]"
        for kind in ("uav_lost", "cable_snap", "payload_mass"):
            for k, fault in enumerate(getattr(self, kind)):
                if fault.at_s >= duration:
                    raise ValueError(
                        f"faults.{kind}[{k}].at_s: {fault.at_s:g} s is not before the mission "
                        f"ends (duration {duration:g} s); it would never happen"
                    )


class EstimationSpec(StrictModel):
    """How the team reads its own signals: ``air_separation`` tells the air's push from the
    cables' pull in the tension estimates the planner balances (averaged over
    ``air_filter_s``; :mod:`tetherlift.estimation.air_separation`)."""

    air_separation: Annotated[bool, Strict()] = True
    air_filter_s: Positive = 10.0

    def build(self):
        """The team's :class:`~tetherlift.estimation.air_separation.AirSeparation`."""
        from tetherlift.estimation.air_separation import AirSeparation

        return AirSeparation(enabled=self.air_separation, filter_s=self.air_filter_s)


class WindSpec(StrictModel):
    """A mean wind and first-order (Dryden) gusts, by linear drag on the UAVs and the payload
    (``uav_drag_n_s_m`` default: 0.1 N s/m per kg of airframe; the payload's is
    ``payload.drag_n_s_m``)."""

    mean_m_s: Vec3 = (0.0, 0.0, 0.0)
    gust_m_s: tuple[NonNegative, NonNegative, NonNegative] = (0.0, 0.0, 0.0)
    gust_time_s: NonNegative = 2.0
    uav_drag_n_s_m: NonNegative | None = None


Seed = Annotated[int, Strict(), Field(ge=0, lt=2**32)]
Rate = Annotated[float, Strict(), Field(ge=0.0, lt=1.0)]


class IdealSensorSpec(StrictModel):
    """``sensors: {kind: ideal}``: every UAV's full state at every step, with white noise
    and a delay, handed straight to the controllers
    (:class:`~tetherlift.sim.sensors.MotionCapture`: the paper's full-state feedback). No
    state estimator stands between them, so lost frames and outliers are refused here: they
    belong to ``kind: lab``, whose estimator bridges the one and gates the other."""

    kind: Literal["ideal"] = "ideal"
    position_noise_m: NonNegative = 0.0
    velocity_noise_m_s: NonNegative = 0.0
    attitude_noise_rad: NonNegative = 0.0
    rate_noise_rad_s: NonNegative = 0.0
    delay_steps: Annotated[int, Strict(), Field(ge=0, le=100_000)] = 0
    dropout_rate: Rate = 0.0
    outlier_rate: Rate = 0.0
    outlier_m: NonNegative = 0.0
    seed: Seed = 0

    @model_validator(mode="after")
    def _no_unfiltered_faults(self):
        for name in ("dropout_rate", "outlier_rate"):
            if getattr(self, name) > 0.0:
                raise ValueError(
                    f"{name}: the ideal sensors hand each UAV's state straight to the "
                    "controllers, with no state estimator to bridge a lost frame or gate an "
                    f"outlier; write kind: lab (motion capture and an IMU through the "
                    f"estimator) for a {name} of {getattr(self, name):g}"
                )
        return self

    def build(self):
        """The sensors this spec describes."""
        from tetherlift.sim.sensors import MotionCapture

        return MotionCapture(**self.model_dump(exclude={"kind"}))


class LabSensorSpec(StrictModel):
    """``sensors: {kind: lab}``: motion capture of position and attitude at its own rate
    with latency, lost frames and outlier bursts, and an onboard IMU, fused by each UAV's
    state estimator (:class:`~tetherlift.sim.sensors.LabSensors`, whose defaults are a
    typical lab's)."""

    kind: Literal["lab"] = "lab"
    mocap_rate_hz: Annotated[float, Strict(), Field(ge=1.0, le=10_000.0)] = datasheets.MOCAP_RATE_HZ
    mocap_latency_s: Annotated[float, Strict(), Field(ge=0.0, le=0.5)] = datasheets.MOCAP_LATENCY_S
    position_noise_m: NonNegative = datasheets.MOCAP_POSITION_NOISE_M
    attitude_noise_rad: NonNegative = datasheets.MOCAP_ATTITUDE_NOISE_RAD
    dropout_rate: Rate = 0.0
    outlier_rate: Rate = 0.0
    outlier_m: NonNegative = 0.05
    outlier_frames: Annotated[float, Strict(), Field(ge=1.0, le=1000.0)] = 3.0
    gyro_noise_density: NonNegative = datasheets.GYRO_NOISE_DENSITY
    gyro_bias_walk: NonNegative = datasheets.GYRO_BIAS_WALK
    accel_noise_density: NonNegative = datasheets.ACCEL_NOISE_DENSITY
    accel_bias_walk: NonNegative = datasheets.ACCEL_BIAS_WALK
    gyro_bias_rad_s: NonNegative = datasheets.GYRO_BIAS_RAD_S
    accel_bias_m_s2: NonNegative = datasheets.ACCEL_BIAS_M_S2
    seed: Seed = 0

    def build(self):
        """The sensors this spec describes."""
        from tetherlift.sim.sensors import LabSensors

        return LabSensors(**self.model_dump(exclude={"kind"}))


SENSOR_KINDS = {"ideal": IdealSensorSpec, "lab": LabSensorSpec}
DEFAULT_SENSOR_KIND = "lab"  # a scenario that names no kind flies a lab's sensing


def _sensor_kind(data) -> str:
    if isinstance(data, dict):
        return data.get("kind", DEFAULT_SENSOR_KIND)
    return getattr(data, "kind", DEFAULT_SENSOR_KIND)


def default_sensors() -> IdealSensorSpec | LabSensorSpec:
    """The sensors of a scenario that names none."""
    return SENSOR_KINDS[DEFAULT_SENSOR_KIND]()


SensorSpec = Annotated[
    Annotated[IdealSensorSpec, Tag("ideal")] | Annotated[LabSensorSpec, Tag("lab")],
    Discriminator(_sensor_kind),
]

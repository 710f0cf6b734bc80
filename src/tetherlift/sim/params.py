"""Physical parameters of the truth simulator, validated once at the edge.

Every class here checks its own fields and raises :class:`tetherlift.ConfigError` naming the
field, the index and the reason. Units are SI: kg, m, s, N, N m, kg m^2.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from tetherlift.errors import ConfigError

GRAVITY_M_S2 = 9.81
"""Magnitude of gravity; the world-frame gravity vector is (0, 0, -GRAVITY_M_S2)."""


class AttitudeModel(IntEnum):
    """How the simulator integrates each UAV's attitude."""

    EULER = 0
    """The paper's (1d)-(1f): ZYX Euler angles whose second derivatives are driven by the
    torques as if Euler rates were body rates (a near-hover model)."""
    SO3 = 1
    """Full rigid body: unit quaternion, body rates, Euler's equation with the gyroscopic term."""


class CableModel(IntEnum):
    """How a cable transmits force."""

    INEXTENSIBLE = 0
    """Unilateral length constraint: taut (exact multiplier) or slack (zero tension)."""
    ELASTIC = 1
    """Tension-only spring-damper: ``max(0, k (r - l) + c r')`` while ``r > l``."""


def _where(name: str, arr: np.ndarray, mask: np.ndarray) -> str | None:
    """``name[i, j]`` of the first True entry of ``mask`` (just ``name`` for a scalar)."""
    if arr.ndim == 0:
        return name if bool(mask) else None
    bad = np.argwhere(mask)
    if not bad.size:
        return None
    return f"{name}{[int(i) for i in bad[0]]}"


def _value(arr: np.ndarray, mask: np.ndarray):
    return arr[()] if arr.ndim == 0 else arr[tuple(np.argwhere(mask)[0])]


def as_array(name: str, value, shape: tuple[int, ...]) -> np.ndarray:
    """Broadcast ``value`` to a float array of ``shape``; reject non-numbers, NaN and infinity."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"{name}: expected numbers, got {value!r}") from None
    try:
        arr = np.broadcast_to(arr, shape).copy()
    except ValueError:
        raise ConfigError(
            f"{name}: expected shape {shape} (or one that broadcasts to it), got {arr.shape}"
        ) from None
    where = _where(name, arr, ~np.isfinite(arr))
    if where:
        raise ConfigError(f"{where}: must be finite, got {_value(arr, ~np.isfinite(arr))}")
    return arr


def require_positive(name: str, arr: np.ndarray) -> None:
    """Raise naming the first entry of ``arr`` that is not strictly positive."""
    where = _where(name, arr, arr <= 0.0)
    if where:
        raise ConfigError(f"{where}: must be > 0, got {_value(arr, arr <= 0.0)}")


def require_non_negative(name: str, arr: np.ndarray) -> None:
    """Raise naming the first entry of ``arr`` that is negative."""
    where = _where(name, arr, arr < 0.0)
    if where:
        raise ConfigError(f"{where}: must be >= 0, got {_value(arr, arr < 0.0)}")


@dataclass(frozen=True)
class UavTeam:
    """The n multirotors. Scalars broadcast to every UAV.

    Attributes
    ----------
    mass : (n,) kg
    inertia : (n, 3) kg m^2, principal moments (Ix, Iy, Iz) about the body axes
    body_radius : (n,) m, radius of the sphere that bounds the airframe (clearances use it)
    thrust_max : (n,) N, collective thrust is clipped to [thrust_min, thrust_max]
    thrust_min : (n,) N
    torque_max : (n, 3) N m, body torques are clipped to [-torque_max, torque_max]
    """

    mass: np.ndarray
    inertia: np.ndarray
    body_radius: np.ndarray
    thrust_max: np.ndarray
    thrust_min: np.ndarray
    torque_max: np.ndarray

    @property
    def n(self) -> int:
        """Number of UAVs."""
        return int(self.mass.shape[0])

    @classmethod
    def build(
        cls,
        n: int,
        mass=4.0,
        inertia=(0.08, 0.08, 0.14),
        body_radius=0.3,
        thrust_max=None,
        thrust_min=0.0,
        torque_max=(5.0, 5.0, 2.0),
    ) -> UavTeam:
        """Validate and broadcast per-UAV parameters.

        ``thrust_max`` defaults to 4 times each UAV's weight (a thrust-to-weight ratio of 4).
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 3:
            raise ConfigError(f"uav count: must be an integer >= 3, got {n!r}")
        n = int(n)
        m = as_array("uav.mass", mass, (n,))
        require_positive("uav.mass", m)
        inertia_arr = as_array("uav.inertia", inertia, (n, 3))
        require_positive("uav.inertia", inertia_arr)
        radius = as_array("uav.body_radius", body_radius, (n,))
        require_positive("uav.body_radius", radius)
        if thrust_max is None:
            thrust_max = 4.0 * GRAVITY_M_S2 * m
        tmax = as_array("uav.thrust_max", thrust_max, (n,))
        require_positive("uav.thrust_max", tmax)
        tmin = as_array("uav.thrust_min", thrust_min, (n,))
        require_non_negative("uav.thrust_min", tmin)
        bad = np.flatnonzero(tmin >= tmax)
        if bad.size:
            i = int(bad[0])
            raise ConfigError(
                f"uav.thrust_min[{i}]: must be below uav.thrust_max ({tmin[i]} >= {tmax[i]})"
            )
        torque = as_array("uav.torque_max", torque_max, (n, 3))
        require_positive("uav.torque_max", torque)
        return cls(m, inertia_arr, radius, tmax, tmin, torque)


@dataclass(frozen=True)
class Payload:
    """The point-mass payload: ``mass`` in kg, and a linear air drag ``drag`` in N s/m
    (force ``-drag * v_L``; default 0, a lossless payload)."""

    mass: float
    drag: float = 0.0

    def __post_init__(self) -> None:
        m = as_array("payload.mass", self.mass, ())
        require_positive("payload.mass", m)
        c = as_array("payload.drag", self.drag, ())
        require_non_negative("payload.drag", c)
        object.__setattr__(self, "mass", float(m))
        object.__setattr__(self, "drag", float(c))


@dataclass(frozen=True)
class Cables:
    """The n massless cables, cable i from UAV i's centre to the payload.

    Attributes
    ----------
    length : (n,) m, rest length
    model : CableModel
    stiffness : (n,) N/m, elastic model only
    damping : (n,) N s/m, elastic model only
    """

    length: np.ndarray
    model: CableModel = CableModel.INEXTENSIBLE
    stiffness: np.ndarray = field(default_factory=lambda: np.zeros(0))
    damping: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def n(self) -> int:
        """Number of cables."""
        return int(self.length.shape[0])

    @classmethod
    def build(
        cls, length: Sequence[float], model="inextensible", stiffness=2.0e4, damping=50.0
    ) -> Cables:
        """Validate cable lengths and the cable model (``"inextensible"`` or ``"elastic"``)."""
        try:
            n = len(length)
        except TypeError:
            raise ConfigError(f"cables.lengths: expected a list, got {length!r}") from None
        lengths = as_array("cables.lengths", length, (n,))
        require_positive("cables.lengths", lengths)
        try:
            kind = model if isinstance(model, CableModel) else CableModel[str(model).upper()]
        except KeyError:
            raise ConfigError(
                f"cables.model: expected 'inextensible' or 'elastic', got {model!r}"
            ) from None
        k = as_array("cables.stiffness", stiffness, (n,))
        c = as_array("cables.damping", damping, (n,))
        if kind == CableModel.ELASTIC:
            require_positive("cables.stiffness", k)
            require_non_negative("cables.damping", c)
        return cls(lengths, kind, k, c)


@dataclass(frozen=True)
class Ground:
    """A horizontal floor at ``height`` (m) with Coulomb friction coefficient ``friction``.

    The payload rests, slides or sticks on it; a UAV whose centre reaches it with its net
    non-cable force pointing down stands on it with zero velocity.
    """

    height: float = 0.0
    friction: float = 0.6

    def __post_init__(self) -> None:
        h = as_array("ground.height", self.height, ())
        mu = as_array("ground.friction", self.friction, ())
        require_non_negative("ground.friction", mu)
        object.__setattr__(self, "height", float(h))
        object.__setattr__(self, "friction", float(mu))


@dataclass(frozen=True)
class Cylinder:
    """A vertical cylinder of infinite height: an obstacle in the xy plane.

    Its centre moves piecewise linearly through ``waypoints`` (k, 2) m at ``times`` (k,) s,
    holding the first waypoint before ``times[0]``, then moves on at ``velocity`` (2,) m/s after
    the last one. A static cylinder has one waypoint and zero velocity; a constant-velocity one
    has one waypoint (its centre at t = 0) and a velocity.
    """

    radius: float
    waypoints: np.ndarray
    times: np.ndarray
    velocity: np.ndarray

    @classmethod
    def build(
        cls, center, radius, velocity=(0.0, 0.0), waypoints=None, times=None, name="obstacle"
    ) -> Cylinder:
        """Validate one cylinder; ``name`` prefixes error messages (e.g. ``obstacles[2]``)."""
        r = as_array(f"{name}.radius", radius, ())
        require_positive(f"{name}.radius", r)
        vel = as_array(f"{name}.velocity", velocity, (2,))
        if waypoints is None:
            wp = as_array(f"{name}.center", center, (2,)).reshape(1, 2)
            t = np.zeros(1)
        else:
            wp_list = np.asarray(waypoints, dtype=object)
            k = len(wp_list)
            if k == 0:
                raise ConfigError(f"{name}.waypoints: must not be empty")
            wp = as_array(f"{name}.waypoints", waypoints, (k, 2))
            if times is None:
                raise ConfigError(f"{name}.times: required with waypoints")
            t = as_array(f"{name}.times", times, (k,))
            if np.any(np.diff(t) <= 0.0):
                raise ConfigError(f"{name}.times: must be strictly increasing, got {t.tolist()}")
        return cls(float(r), wp, t, vel)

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
from tetherlift.validation import as_array, require_non_negative, require_positive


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

    def with_mass(self, mass: float) -> Payload:
        """The same payload with another mass (cargo picked up or dropped)."""
        return Payload(mass, self.drag)


@dataclass(frozen=True)
class RigidPayload:
    """A rigid-body payload (6 DOF): a box of ``size`` (3,) m centred on its centre of mass,
    with each cable tied at its own point on it.

    Attributes
    ----------
    mass : kg.
    inertia : (3, 3) kg m^2 about the centre of mass, body frame (symmetric, positive
        definite, each principal moment at most the sum of the other two), or its three
        principal moments; ``None`` is the solid box's, ``mass (b^2 + c^2) / 12`` and so on.
    attachments : (n, 3) m, where cable i is tied, body frame (one row per cable).
    size : (3,) m, the box's edges along the body axes: it rests on and lifts off the floor
        at its 8 corners.
    drag : N s/m, linear air drag on its centre of mass (as :class:`Payload`'s).
    angular_drag : N m s/rad, air drag on its turning, ``-angular_drag omega`` (0: none).
    """

    mass: float
    attachments: np.ndarray
    size: np.ndarray
    inertia: np.ndarray | None = None
    drag: float = 0.0
    angular_drag: float = 0.0

    def __post_init__(self) -> None:
        m = as_array("payload.mass", self.mass, ())
        require_positive("payload.mass", m)
        size = as_array("payload.size", self.size, (3,))
        require_positive("payload.size", size)
        try:
            n = len(self.attachments)
        except TypeError:
            raise ConfigError(
                f"payload.attachments: expected one [x, y, z] per cable, got {self.attachments!r}"
            ) from None
        attach = as_array("payload.attachments", self.attachments, (n, 3))
        if self.inertia is None:
            a, b, c = size**2
            inertia = float(m) / 12.0 * np.diag([b + c, a + c, a + b])
        else:
            given = np.asarray(self.inertia, dtype=object)
            shape = (3,) if given.ndim == 1 else (3, 3)
            inertia = as_array("payload.inertia", self.inertia, shape)
            inertia = np.diag(inertia) if shape == (3,) else inertia
        if not np.allclose(inertia, inertia.T, rtol=1e-12, atol=1e-15):
            raise ConfigError(f"payload.inertia: must be symmetric, got {inertia.tolist()}")
        moments = np.linalg.eigvalsh(inertia)
        if moments[0] <= 0.0:
            raise ConfigError(
                f"payload.inertia: must be positive definite, got moments {moments.tolist()}"
            )
        if moments[2] > moments[0] + moments[1] * (1.0 + 1e-9):
            raise ConfigError(
                f"payload.inertia: principal moments {moments.tolist()} break the triangle "
                "inequality (no rigid body has them)"
            )
        for name in ("drag", "angular_drag"):
            value = as_array(f"payload.{name}", getattr(self, name), ())
            require_non_negative(f"payload.{name}", value)
            object.__setattr__(self, name, float(value))
        object.__setattr__(self, "mass", float(m))
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "attachments", attach)
        object.__setattr__(self, "inertia", inertia)

    @property
    def corners(self) -> np.ndarray:
        """(8, 3) m, the box's corners in the body frame (:func:`box_corners`)."""
        return box_corners(self.size)

    def with_mass(self, mass: float) -> RigidPayload:
        """The same body with another mass (its inertia scaled with it)."""
        return RigidPayload(
            mass,
            self.attachments,
            self.size,
            self.inertia * (float(mass) / self.mass),
            self.drag,
            self.angular_drag,
        )


MASS_RATIO_LIMIT = 1e6  # n * (heaviest UAV / payload) up to which tensions solve to 1e-5


def check_mass_ratio(uav_mass, payload_mass: float, kinematic=None) -> None:
    """Refuse a team so much heavier than its payload that the cable tensions cannot be
    solved accurately.

    With UAVs M times heavier than the payload, the cables' Delassus matrix is the payload's
    rank-3 part plus a UAV part M times smaller, and the tensions of more than three cables
    are set by that small part alone: their relative error grows as about 1.6e-12 n M
    (measured on rings of 4 to 1,024 UAVs, ``tests/sim/test_statics.py``). Up to
    ``n M = MASS_RATIO_LIMIT`` it stays below 1e-5; beyond, the solve may not converge.
    Kinematic UAVs do not count (they are held, not solved for).
    """
    mass = np.asarray(uav_mass, dtype=float)
    if kinematic is not None:
        mass = mass[~np.asarray(kinematic, dtype=bool)]
    if mass.size == 0:
        return
    ratio = float(mass.max()) / float(payload_mass)
    if ratio * mass.size > MASS_RATIO_LIMIT:
        raise ConfigError(
            f"payload.mass: {payload_mass:g} kg is {ratio:.3g} times lighter than the heaviest "
            f"UAV ({mass.max():g} kg); with {mass.size} UAVs the cable tensions cannot be "
            f"solved accurately beyond n x ratio = {MASS_RATIO_LIMIT:.0e} (here "
            f"{ratio * mass.size:.3g})"
        )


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


@dataclass(frozen=True)
class Faults:
    """What breaks during a flight (truth side: the team is not told).

    Attributes
    ----------
    uav_lost_s : (n,) s, when each UAV's rotors stop (its thrust and torques drop to zero;
        ``inf``: never).
    cable_cut_s : (n,) s, when each cable snaps, or is released from its UAV (from then it
        carries nothing; ``inf``: never).
    """

    uav_lost_s: np.ndarray
    cable_cut_s: np.ndarray

    @classmethod
    def none(cls, n: int) -> Faults:
        """No faults for n UAVs."""
        return cls(np.full(n, np.inf), np.full(n, np.inf))

    @classmethod
    def build(cls, n: int, uav_lost=(), cable_cut=()) -> Faults:
        """From ``(uav, at_s)`` pairs: rotors stopping and cables cut."""
        lost, cut = np.full(n, np.inf), np.full(n, np.inf)
        for name, pairs, times in (("uav_lost", uav_lost, lost), ("cable_cut", cable_cut, cut)):
            for k, (i, at_s) in enumerate(pairs):
                if not 0 <= int(i) < n:
                    raise ConfigError(
                        f"faults.{name}[{k}]: index {i} is not a UAV of a team of {n} "
                        "(indices from 0)"
                    )
                t = as_array(f"faults.{name}[{k}].at_s", at_s, ())
                require_non_negative(f"faults.{name}[{k}].at_s", t)
                times[int(i)] = min(times[int(i)], float(t))
        return cls(lost, cut)

    def check(self, n: int) -> None:
        """Shapes and values for a team of n."""
        for name in ("uav_lost_s", "cable_cut_s"):
            times = np.asarray(getattr(self, name), dtype=float)
            if times.shape != (n,) or np.any(np.isnan(times)) or np.any(times < 0.0):
                raise ConfigError(f"faults.{name}: need {n} times >= 0 s (inf: never)")


DRAG_PER_KG = 0.1  # N s/m of linear air drag per kg of airframe, when none is given


@dataclass(frozen=True)
class Wind:
    """A mean wind plus gusts, pushing the UAVs and the payload by linear drag.

    The gusts follow the first-order (Dryden) form on each axis: an Ornstein-Uhlenbeck
    process of standard deviation ``gust_m_s`` and correlation time ``gust_time_s``. A UAV of
    drag ``c`` (N s/m) feels ``c (w - v)``; the payload its own ``Payload.drag`` times the
    same relative velocity.

    Attributes
    ----------
    mean_m_s : (3,) m/s.  gust_m_s : (3,) m/s.  gust_time_s : s (0: no gusts).
    uav_drag_n_s_m : N s/m per UAV, or ``None`` for ``DRAG_PER_KG`` times its mass.
    seed : the gusts' random stream (the simulator's own: the same seed blows the same
        gusts whatever else draws numbers).
    """

    mean_m_s: tuple = (0.0, 0.0, 0.0)
    gust_m_s: tuple = (0.0, 0.0, 0.0)
    gust_time_s: float = 0.0
    uav_drag_n_s_m: float | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("mean_m_s", "gust_m_s"):
            value = as_array(f"wind.{name}", getattr(self, name), (3,))
            object.__setattr__(self, name, tuple(float(x) for x in value))
        require_non_negative("wind.gust_m_s", np.array(self.gust_m_s))
        require_non_negative("wind.gust_time_s", as_array("wind.gust_time_s", self.gust_time_s, ()))
        if self.uav_drag_n_s_m is not None:
            drag = as_array("wind.uav_drag_n_s_m", self.uav_drag_n_s_m, ())
            require_non_negative("wind.uav_drag_n_s_m", drag)

    def drag_per_uav(self, mass: np.ndarray) -> np.ndarray:
        """(n,) N s/m."""
        if self.uav_drag_n_s_m is None:
            return DRAG_PER_KG * np.asarray(mass, dtype=float)
        return np.full(len(mass), float(self.uav_drag_n_s_m))


def box_corners(size: np.ndarray) -> np.ndarray:
    """(8, 3) m: the corners of a box of ``size`` (3,) m centred on its body frame's origin,
    corner c with the signs of bits 2, 1, 0 of c on x, y, z."""
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    return 0.5 * signs * np.asarray(size, dtype=float)

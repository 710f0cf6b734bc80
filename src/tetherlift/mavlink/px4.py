"""What a PX4 vehicle does in offboard, as one state machine per simulated vehicle.

PX4 encodes its flight mode in HEARTBEAT's ``custom_mode``: the main mode in bits 16-23,
the sub-mode (of AUTO) in bits 24-31. The rules kept here are those a team's bridge must
get right (PX4's commander, offboard and failsafe logic):

* arming is refused (COMMAND_ACK ``DENIED``) unless setpoints are streaming: the last
  arrived less than ``stream_timeout_s`` ago;
* OFFBOARD is accepted only while setpoints stream;
* in OFFBOARD, setpoints that stop for ``stream_timeout_s`` trigger the failsafe: HOLD
  (AUTO_LOITER, the position where it happened) for ``hold_s``, then LAND (AUTO_LAND); a
  landed vehicle disarms;
* disarming in the air is refused unless forced (param2 = 21196, PX4's magic number);
* without a valid local position estimate (the fleet's ``vision_timeout_s``: no external
  vision lately) arming and the modes that hold a position are refused, and an armed vehicle
  that loses it lands.

Time is the caller's (simulated or wall clock, s); nothing here does I/O.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

FORCE_DISARM = 21196  # COMMAND_LONG param2 that forces a disarm in the air (PX4)


class MainMode(IntEnum):
    """PX4's main modes (``custom_mode`` bits 16-23)."""

    MANUAL = 1
    ALTCTL = 2
    POSCTL = 3
    AUTO = 4
    ACRO = 5
    OFFBOARD = 6
    STABILIZED = 7


class AutoMode(IntEnum):
    """PX4's AUTO sub-modes (``custom_mode`` bits 24-31)."""

    READY = 1
    TAKEOFF = 2
    LOITER = 3
    MISSION = 4
    RTL = 5
    LAND = 6


class Flight(IntEnum):
    """What the vehicle flies now (the autopilot kernel's mode numbers)."""

    DISARMED = 0
    OFFBOARD_ATTITUDE = 1  # SET_ATTITUDE_TARGET: attitude and normalised thrust
    OFFBOARD_POSITION = 2  # SET_POSITION_TARGET_LOCAL_NED: position, velocity, acceleration
    HOLD = 3  # its own position loop on the place the failsafe began
    LAND = 4  # its own position loop, descending


def custom_mode(main: MainMode, sub: int = 0) -> int:
    """HEARTBEAT's ``custom_mode`` for a PX4 mode."""
    return (int(main) << 16) | (int(sub) << 24)


def decode_custom_mode(value: int) -> tuple[int, int]:
    """(main mode, sub-mode) of a ``custom_mode``."""
    return (int(value) >> 16) & 0xFF, (int(value) >> 24) & 0xFF


@dataclass
class OffboardVehicle:
    """One vehicle's commander: armed state, mode, setpoint stream and failsafe.

    Attributes
    ----------
    stream_timeout_s : s, setpoints older than this are no stream (PX4's COM_OF_LOSS_T).
    hold_s : s, the failsafe's hold before it lands.
    """

    stream_timeout_s: float = 0.5
    hold_s: float = 5.0
    armed: bool = False
    main: MainMode = MainMode.POSCTL
    sub: int = 0
    flight: Flight = Flight.DISARMED
    last_setpoint_s: float = -1e9
    setpoint_kind: Flight = Flight.OFFBOARD_ATTITUDE
    failsafe_since_s: float | None = None
    position_valid: bool = True  # its local position estimate (see position_estimate)
    events: list[str] = field(default_factory=list)

    def streaming(self, now_s: float) -> bool:
        """Whether setpoints are arriving."""
        return now_s - self.last_setpoint_s < self.stream_timeout_s

    def setpoint(self, now_s: float, kind: Flight) -> None:
        """A setpoint arrived (``kind``: OFFBOARD_ATTITUDE or OFFBOARD_POSITION)."""
        self.last_setpoint_s = now_s
        self.setpoint_kind = kind
        if self.armed and self.main == MainMode.OFFBOARD:
            self.flight = kind

    def arm(self, now_s: float, arm: bool, force: bool = False, landed: bool = True) -> bool:
        """Arm or disarm; False when refused."""
        if arm:
            if not self.position_valid:
                self.events.append(f"{now_s:.3f} s: arming refused, no position estimate")
                return False
            if not self.streaming(now_s):
                self.events.append(f"{now_s:.3f} s: arming refused, no setpoint stream")
                return False
            self.armed = True
            offboard = self.main == MainMode.OFFBOARD
            self.flight = self.setpoint_kind if offboard else Flight.HOLD  # holds where it is
            self.events.append(f"{now_s:.3f} s: armed")
            return True
        if not landed and not force:
            self.events.append(f"{now_s:.3f} s: disarming refused in the air")
            return False
        self._disarm(now_s)
        return True

    def set_mode(self, now_s: float, main: int, sub: int = 0) -> bool:
        """Switch to a PX4 mode; False when refused."""
        if main == MainMode.OFFBOARD:
            if not self.streaming(now_s):
                self.events.append(f"{now_s:.3f} s: offboard refused, no setpoint stream")
                return False
            self.main, self.sub, self.failsafe_since_s = MainMode.OFFBOARD, 0, None
            if self.armed:
                self.flight = self.setpoint_kind
            self.events.append(f"{now_s:.3f} s: offboard")
            return True
        needs_position = main == MainMode.POSCTL or (
            main == MainMode.AUTO and sub == AutoMode.LOITER
        )
        if needs_position and not self.position_valid:
            self.events.append(f"{now_s:.3f} s: mode {main}/{sub} refused, no position estimate")
            return False
        if main == MainMode.AUTO and sub in (AutoMode.LOITER, AutoMode.LAND):
            self.main, self.sub = MainMode.AUTO, int(sub)
            if self.armed:
                self.flight = Flight.HOLD if sub == AutoMode.LOITER else Flight.LAND
            self.events.append(f"{now_s:.3f} s: {AutoMode(sub).name.lower()}")
            return True
        if main in (MainMode.POSCTL, MainMode.ALTCTL):
            self.main, self.sub = MainMode(main), 0
            if self.armed:
                self.flight = Flight.HOLD
            return True
        self.events.append(f"{now_s:.3f} s: mode {main}/{sub} not supported")
        return False

    def position_estimate(self, now_s: float, valid: bool) -> None:
        """Whether its local position estimate is valid now; an armed vehicle that loses it
        lands (PX4's position-loss failsafe)."""
        lost = self.position_valid and not valid
        self.position_valid = valid
        if lost and self.armed and self.flight != Flight.LAND:
            self.main, self.sub = MainMode.AUTO, int(AutoMode.LAND)
            self.flight = Flight.LAND
            self.events.append(f"{now_s:.3f} s: position estimate lost, land")

    def tick(self, now_s: float, landed: bool) -> None:
        """Advance the failsafe to ``now_s``: lost stream in offboard -> HOLD, then LAND after
        ``hold_s``; a landed vehicle in LAND disarms."""
        if not self.armed:
            return
        if self.main == MainMode.OFFBOARD and not self.streaming(now_s):
            self.main, self.sub = MainMode.AUTO, int(AutoMode.LOITER)
            self.flight = Flight.HOLD
            self.failsafe_since_s = now_s
            self.events.append(f"{now_s:.3f} s: setpoints lost, hold")
        if (
            self.flight == Flight.HOLD
            and self.failsafe_since_s is not None
            and now_s - self.failsafe_since_s >= self.hold_s
        ):
            self.main, self.sub = MainMode.AUTO, int(AutoMode.LAND)
            self.flight = Flight.LAND
            self.events.append(f"{now_s:.3f} s: land")
        if self.flight == Flight.LAND and landed:
            self._disarm(now_s)

    def _disarm(self, now_s: float) -> None:
        self.armed = False
        self.flight = Flight.DISARMED
        self.failsafe_since_s = None
        self.events.append(f"{now_s:.3f} s: disarmed")

    @property
    def custom_mode(self) -> int:
        """HEARTBEAT's ``custom_mode`` now."""
        return custom_mode(self.main, self.sub)

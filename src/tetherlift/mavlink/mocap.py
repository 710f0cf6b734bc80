"""Motion capture for a flight over MAVLink: the rigid bodies' poses, read in the background.

:class:`MotionCaptureSystem` reads a lab's motion-capture system through libmotioncapture
(the ``motioncapture`` package, the library Crazyswarm2 reads its systems with): Vicon,
OptiTrack, Qualisys, VRPN, NOKOV, FZMotion, or ``mock`` (fixed bodies, for trying the
wiring). A thread waits for each frame and keeps the newest pose of every rigid body with
the time it arrived on the bridge's clock; :meth:`MotionCaptureSystem.latest` hands it out
without waiting. The bridge forwards each vehicle's body to that vehicle as external vision
(ODOMETRY, see :meth:`~tetherlift.mavlink.team_link.TeamLink.vision`), as PX4 labs do.

Poses are taken as the system gives them, in metres and as a body-to-world quaternion, and
read as tetherlift's world (x, y horizontal, z up; the scenario's origin) and body (FLU)
frames: set the system's world z up and its origin where the scenario's is, and each rigid
body's axes forward, left, up on its vehicle.

Any object with ``latest(name) -> MocapPose | None`` and ``close()`` can stand in for it (a
test feeds the simulator's truth this way).
"""

from __future__ import annotations

import threading
import time
from typing import NamedTuple

import numpy as np

from tetherlift.errors import ConfigError


class MocapPose(NamedTuple):
    """One rigid body's pose as it arrived."""

    time_s: float  # on the bridge's clock, s
    pos: np.ndarray  # (3,) m, world (z up)
    quat: np.ndarray  # (4,) body to world, (w, x, y, z)


def load_motioncapture():
    """The ``motioncapture`` module; a ConfigError naming the extra when it is missing."""
    try:
        import motioncapture
    except ImportError:
        raise ConfigError(
            "--mocap: needs the motioncapture package (pip install 'tetherlift[vehicles]')"
        ) from None
    return motioncapture


class MotionCaptureSystem:
    """A motion-capture system read in a background thread (see the module docstring).

    Parameters
    ----------
    kind : libmotioncapture's system type (``vicon``, ``optitrack``, ``qualisys``, ``vrpn``,
        ``nokov``, ``fzmotion``, ``mock``, ...).
    options : its connection options (``hostname``, ...; ``mock``: ``rigid_bodies``).
    clock : the bridge's clock, s.
    """

    def __init__(self, kind: str, options: dict[str, str], clock=time.monotonic) -> None:
        motioncapture = load_motioncapture()
        try:
            self._system = motioncapture.connect(kind, {k: str(v) for k, v in options.items()})
        except RuntimeError as err:
            raise ConfigError(f"--mocap: {kind} could not be reached: {err}") from None
        self.clock = clock
        self.frames = 0
        self._poses: dict[str, MocapPose] = {}
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._error: str | None = None
        self._thread = threading.Thread(target=self._read, name="mocap", daemon=True)
        self._thread.start()

    def _read(self) -> None:
        while not self._stop.is_set():
            try:
                self._system.waitForNextFrame()
                bodies = self._system.rigidBodies
            except RuntimeError as err:  # the system went away: no more poses
                self._error = str(err)
                return
            now = self.clock()
            poses = {}
            for name, body in bodies.items():
                r = body.rotation
                quat = np.array([r.w, r.x, r.y, r.z], dtype=float)
                pos = np.array(body.position, dtype=float)
                if np.all(np.isfinite(pos)) and np.all(np.isfinite(quat)):  # not occluded
                    poses[name] = MocapPose(now, pos, quat / np.linalg.norm(quat))
            with self._lock:
                self._poses.update(poses)
                self.frames += 1

    def latest(self, name: str) -> MocapPose | None:
        """The newest pose of rigid body ``name``, or None if it was never seen."""
        with self._lock:
            return self._poses.get(name)

    @property
    def error(self) -> str | None:
        """Why the reading stopped, if it did."""
        return self._error

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=1.0)

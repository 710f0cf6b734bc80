"""The closed loop: :class:`ClosedLoop` (plug-ins, signals, log) and the compiled body of a
step (:mod:`tetherlift.loop.compiled`)."""

from tetherlift.loop.closed_loop import ClosedLoop
from tetherlift.runlog import RunLog

__all__ = ["ClosedLoop", "RunLog"]

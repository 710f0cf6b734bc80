"""The closed loop: :class:`ClosedLoop` (the simulator and the sensors under the team's side),
the team's side itself (:mod:`tetherlift.loop.team`), the boxes declared once
(:mod:`tetherlift.loop.stack`) and the loop body (:mod:`tetherlift.loop.template`).

``ClosedLoop`` and ``RunLog`` are imported when first asked for: a runner that flies only
the team's side (the MAVLink bridge) imports ``tetherlift.loop.team`` without loading the
simulator's modules.
"""

__all__ = ["ClosedLoop", "RunLog"]


def __getattr__(name: str):
    if name == "ClosedLoop":
        from tetherlift.loop.closed_loop import ClosedLoop

        return ClosedLoop
    if name == "RunLog":
        from tetherlift.runlog import RunLog

        return RunLog
    raise AttributeError(f"module 'tetherlift.loop' has no attribute {name!r}")

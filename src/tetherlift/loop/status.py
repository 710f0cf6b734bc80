"""What a loop status and a loss call mean, in words every runner shows the same way.

A box's step returns a :class:`~tetherlift.contracts.LoopStatus` as an int; the team's own
stack answers two of them itself (:meth:`~tetherlift.loop.ClosedLoop.respond`: ``REPLAN``,
the planner routes; ``UAV_LOST``, the team re-forms), and every other one ends the flight.
Runners (``tetherlift run``, the environments, the bridge) report either by these messages,
never by the number.
"""

from __future__ import annotations

from tetherlift.contracts import LoopStatus
from tetherlift.estimation.loss_monitor import LossCause
from tetherlift.loop.stack import ANSWERED, box_of

__all__ = ["ANSWERED", "loss_message", "status_message"]

LOSS_CAUSES = {
    LossCause.CABLE: "cable released",
    LossCause.NOT_FOLLOWING: "not following its commands",
    LossCause.THRUST_LOST: "its thrust lost (its rotors no longer give what it commands)",
}

WHAT = {
    LoopStatus.TENSION_SOLVE: "the simulator's cable tension solve failed (its pivot limit)",
    LoopStatus.INPUT_NONFINITE: "an input given to the simulator is not finite",
    LoopStatus.CONTROL_NONFINITE: "the controller's command or its inputs are not finite",
    LoopStatus.REPLAN: "the planner asked for a route",
    LoopStatus.UAV_LOST: "the team called a UAV lost",
}


def status_message(status: int, time_s: float) -> str:
    """What ending on ``status`` at ``time_s`` s means, by name and by the box that returned
    it (``"the simulator's UAV position is not finite at t = 3.210 s"``)."""
    try:
        named = LoopStatus(int(status))
    except ValueError:
        return f"an unknown loop status {int(status)} at t = {time_s:.3f} s"
    box = box_of(named)
    if named in WHAT:
        what = WHAT[named]
    elif box is not None and box.name == "simulator":
        what = f"the simulator's {named.quantity} is not finite"
    else:
        what = "the flight goes on" if named == LoopStatus.OK else named.name
    return f"{what} at t = {time_s:.3f} s"


def loss_message(uav: int, cause: int, at_s: float) -> str:
    """One loss call in words: ``"UAV 3 lost: cable released (called at 29.12 s)"`` (``uav``
    counted from 0, as the arrays count; the message from 1, as scenario files do)."""
    why = LOSS_CAUSES.get(LossCause(int(cause)), "no cause recorded")
    return f"UAV {uav + 1} lost: {why} (called at {at_s:.2f} s)"

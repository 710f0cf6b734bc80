"""The closed loop's boxes, declared once: their order, signals, rates and statuses.

Every box is one function ``step(params, state, signals) -> status`` (its params and state a
:class:`~tetherlift.contracts.BoxArrays`, its signals a named tuple of
:mod:`tetherlift.contracts`). :data:`STACK` lists them in the order one control step runs
them; the loop body (:mod:`tetherlift.loop.template`) follows it, ``tetherlift bench loop
--parts`` times each box by it (:class:`Part`), and every runner names a status by it
(:mod:`tetherlift.loop.status`): what each box may return, and what the stack does then.

A status the stack *answers* (:data:`ANSWERED`: a route asked for, a UAV called lost) is acted
on by :meth:`~tetherlift.loop.ClosedLoop.respond`, the one place every runner calls, and the
flight goes on; every other status ends the flight, named.

:func:`stack_table` writes the stack as the table of the docs' layout page (a test holds the
page to it).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

from tetherlift.contracts import (
    AirSignals,
    ControllerSignals,
    EstimatorSignals,
    LoopStatus,
    MonitorSignals,
    PlannerSignals,
    SensorSignals,
    SimulatorSignals,
)

GOES_ON = "the flight goes on"
ENDS = "the flight ends: the run reports it and keeps what it computed"


@dataclass(frozen=True)
class Box:
    """One box of the loop: its name, the function that steps it (module:function; the
    planner's and the controller's are plug-ins), the signals it reads and writes, which side
    of the information boundary it is on, when it steps, and each status it may return with
    what the stack does then."""

    name: str
    step: str
    signals: type
    side: str  # "truth" (knows the payload and the cables) or "team"
    rate: str
    statuses: dict[LoopStatus, str] = field(default_factory=dict)


# the simulator's: a quantity of its state not finite, its tension solve, an input from Python
_DIVERGED = {
    status: ENDS
    for status in LoopStatus
    if (status.quantity and status != LoopStatus.CONTROL_NONFINITE)
    or status == LoopStatus.TENSION_SOLVE
}

STACK: tuple[Box, ...] = (
    Box(
        "sensors",
        "tetherlift.sim.sensors:observe",
        SensorSignals,
        "truth",
        "every control step (lab sensors: the IMU each step, frames at the mocap rate)",
    ),
    Box(
        "estimator",
        "tetherlift.estimation.state_estimator:estimate_states",
        EstimatorSignals,
        "team",
        "every control step, with lab sensors (ideal ones write the observation themselves)",
    ),
    Box(
        "planner",
        "plug-in (kind tension-balance: tetherlift.plan.planner:plan_step)",
        PlannerSignals,
        "team",
        "every control step once it takes over (before: tetherlift.plan.scripted)",
        {LoopStatus.REPLAN: f"the planner routes (Planner.replan); {GOES_ON}"},
    ),
    Box(
        "controller",
        "plug-in (kind smc: tetherlift.control.stack:smc_step)",
        ControllerSignals,
        "team",
        "every control step",
        {LoopStatus.CONTROL_NONFINITE: ENDS},
    ),
    Box(
        "air",
        "tetherlift.estimation.air_separation:separate_air",
        AirSignals,
        "team",
        "every control step",
    ),
    Box(
        "monitor",
        "tetherlift.estimation.loss_monitor:watch_losses",
        MonitorSignals,
        "team",
        "every CHECK_S while the planner flies",
        {
            LoopStatus.UAV_LOST: (
                "the team re-forms without the UAVs it lost (ClosedLoop.respond: a planner "
                f"built for the others, the lost ones sent clear); {GOES_ON}"
            )
        },
    ),
    Box(
        "simulator",
        "tetherlift.sim.kernel:step_kernel",
        SimulatorSignals,
        "truth",
        "every control step, after the team's commands",
        _DIVERGED,
    ),
)

# a box's place in STACK, as the kernels compare it (tetherlift bench loop --parts); LOG: the
# log row, timed as a part of its own
_PARTS = [(box.name.upper(), k) for k, box in enumerate(STACK)]
Part = IntEnum("Part", [*_PARTS, ("LOG", len(STACK))])
PARTS = tuple(part.name.lower() for part in Part)

ANSWERED = frozenset(
    int(status)
    for box in STACK
    for status, response in box.statuses.items()
    if response.endswith(GOES_ON)
)


def box_of(status: int) -> Box | None:
    """The box that returns ``status`` (None for OK or a status no box declares)."""
    for box in STACK:
        if status in box.statuses:
            return box
    return None


def stack_table() -> str:
    """The stack as a Markdown table: each box in order, its step, signals, side, rate, and
    its statuses with the stack's response."""
    rows = [
        "| # | box | step | signals | side | steps | statuses: what the stack does |",
        "|---|---|---|---|---|---|---|",
    ]
    for k, box in enumerate(STACK, start=1):
        responses: dict[str, list[str]] = {}
        for status, response in box.statuses.items():
            responses.setdefault(response, []).append(f"`{status.name}`")
        said = "; ".join(f"{', '.join(names)}: {r}" for r, names in responses.items())
        rows.append(
            f"| {k} | {box.name} | `{box.step}` | `{box.signals.__name__}` | {box.side} | "
            f"{box.rate} | {said or 'none (always OK)'} |"
        )
    return "\n".join(rows) + "\n"

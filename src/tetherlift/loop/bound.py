"""The closed loop's arguments by name, bound once with :func:`tetherlift.binding.bind`
(the generated ``run_bound`` and ``run_team_bound`` of :mod:`tetherlift.loop.template`
unpack them inside compiled code)."""

from __future__ import annotations

from typing import Any, NamedTuple


class TeamArguments(NamedTuple):
    """What one step of the team's side reads and writes (``team_step`` of the generated
    loop): each box's :class:`~tetherlift.contracts.BoxArrays`, the crew and the signals."""

    script: Any  # the scripted phase before the planner: BoxArrays(ScriptParams, its clock)
    planner: Any  # the planner's BoxArrays
    controller: Any  # the controller's BoxArrays
    air: Any  # the air separation's BoxArrays
    monitor: Any  # the loss monitor's BoxArrays
    crew: Any  # the tetherlift.loop.crew.Crew the planner flies
    signals: Any  # the Signals between the boxes
    plan_start_step: int  # the control step the planner takes over at


class LoopArguments(NamedTuple):
    """The closed loop's arguments, by name: the truth's, the team's sensing and its side
    (each box a :class:`~tetherlift.contracts.BoxArrays`) and the log."""

    model: Any  # the simulator's ModelArrays
    st: Any  # its live StateArrays
    ws: Any  # its Workspace
    sensor: Any  # the sensors' BoxArrays
    estimator: Any  # the state estimator's BoxArrays
    team: TeamArguments  # the team's side
    f_ext: Any  # (n, 3) N, a constant external force on each UAV
    log: Any  # the LogArrays rows are written into


def loop_keywords(args: LoopArguments) -> dict:
    """``args``'s fields and its team's, by name, as the generated loop's ``run_steps``
    takes them (one argument each: the loop reading them out of one nested argument runs
    5 % slower a step, see its docstring)."""
    fields = args._asdict()
    return {**fields.pop("team")._asdict(), **fields}

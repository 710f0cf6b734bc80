"""The closed loop's arguments by name, bound once with :func:`tetherlift.binding.bind`
(the generated ``run_bound`` of :mod:`tetherlift.loop.compiled` unpacks them inside compiled
code)."""

from __future__ import annotations

from typing import Any, NamedTuple


class LoopArguments(NamedTuple):
    """The arguments of the generated ``run_steps`` but the last two (``log_every``,
    ``n_steps``), by name: each a stage's (params, state) or the signals and log they share."""

    model: Any  # the simulator's ModelArrays
    st: Any  # its live StateArrays
    ws: Any  # its Workspace
    sensor: Any  # the sensors' (params, state)
    estimator: Any  # the state estimator's (params, state)
    air: Any  # the air separation's (params, state)
    monitor: Any  # the loss monitor's (params, state)
    crew: Any  # (active UAV indices, their observation, estimates and reference buffers)
    signals: Any  # the Signals between the stages
    planner: Any  # the planner's (params, state)
    controller: Any  # the controller's (params, state)
    script: Any  # the scripted phase before the planner: (ScriptParams, its clock)
    plan_start_step: int  # the step the planner takes over at
    f_ext: Any  # (n, 3) N, a constant external force on each UAV
    log: Any  # the LogArrays rows are written into

"""Loop arguments bound once, so that a short batch of steps costs no argument unboxing.

Calling a compiled function from Python unboxes every array of every named-tuple argument:
the closed loop's ~200 arrays cost about 40 us per call, four times the ten control steps of
a learning environment's step. :func:`bind` packs them once into a numba structref (a single
pointer crossing from Python); the generated ``run_bound`` of :mod:`tetherlift.loop.compiled`
unpacks them inside compiled code. The arrays are shared, not copied: the Python side sees
every change.
"""

from __future__ import annotations

from typing import Any, NamedTuple

from numba import njit, types
from numba.experimental import structref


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


@structref.register
class LoopArgsType(types.StructRef):
    """The numba type of :class:`LoopArgs`."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class LoopArgs(structref.StructRefProxy):
    """The closed loop's arguments, bound (see the module docstring)."""


structref.define_proxy(LoopArgs, LoopArgsType, ["args"])


@njit(cache=True)
def bind(args) -> LoopArgs:
    """Bind the :class:`LoopArguments` of ``run_steps``."""
    return LoopArgs(args)

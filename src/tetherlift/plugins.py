"""The two plug-in points of the closed loop: a :class:`Planner` and a :class:`Controller`.

Both follow one pattern (RotorPy's controller template, typed, and split so that numba can
compile the step): an object holds fixed ``params`` and mutable ``state``, each a named tuple
of numbers and numpy arrays, and names a ``step`` function that advances it by one control
step, reading and writing only the signal buffers of :mod:`tetherlift.contracts`. The loop
calls ``step(params, state, signals) -> status`` once per control step (1 kHz by default):
``signals`` a named tuple (:class:`~tetherlift.contracts.PlannerSignals`,
:class:`~tetherlift.contracts.ControllerSignals`), ``status`` a
:class:`~tetherlift.contracts.LoopStatus` as an int, 0 to carry on. Every box of the loop
(sensors, state estimator, simulator) has this contract.

* If ``step`` is a numba-compiled function (``@numba.njit``, or :func:`tetherlift.jit.kernel`),
  the loop is compiled around it, with no dispatch cost: a loop is specialised per pair of
  step functions and cached on disk (:mod:`tetherlift.loop.compiled`).
* Otherwise ``step`` is called from a Python loop over the same compiled simulator, sensors
  and log: slower (tens to hundreds of microseconds per step), with the same log, metrics,
  figures and sweeps. A numba function runs that way too with ``ClosedLoop(..., compiled=
  False)`` (the loop then calls its pure-Python ``py_func``). The two give identical logs when
  the step does the same floating-point operations in both: write a square as ``x * x``
  (numba's ``x ** 2`` and Python's ``pow`` round differently in the last bit).
* A compiled step must not allocate (no array expressions such as ``a - b`` on arrays, no
  ``np.zeros``): the loop runs without numba's memory manager, which would make every step
  several times slower. Keep scratch arrays in the state.

A plug-in is built from a :class:`PlannerContext` or :class:`ControllerContext`: what the team
knows before it flies (its own airframes, the start, the control step). Neither context, nor
any signal, carries the payload's mass or state or the cable lengths: a plug-in cannot read
them. A YAML scenario names a plug-in class by ``kind: "package.module:ClassName"``; the class
is called as ``ClassName(context, **fields)``, its fields validated by its ``Config`` pydantic
model when it has one (see :mod:`tetherlift.scenarios.kinds`).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from tetherlift.errors import ConfigError
from tetherlift.vehicles import UavTeam


@dataclass(frozen=True)
class PlannerContext:
    """What a planner is built from.

    Attributes
    ----------
    team : the UAVs' own airframes (masses, body radii, thrust limits).
    start : (n, 3) m, the desired positions it takes over (at rest) when it starts.
    dt : s, the control step.
    waypoints : (k, 3) m, points to fly through in order before the observation's target.
    crew : (n,) int64, which of the loop's UAVs (counted from 0) the planner's rows are, in
        order: all of them at the start, the others after the team lost some; ``None``: all.
    """

    team: UavTeam
    start: np.ndarray
    dt: float
    waypoints: np.ndarray
    crew: np.ndarray | None = None


@dataclass(frozen=True)
class ControllerContext:
    """What a controller is built from: the UAVs' own airframes, the control step (s) and
    where they start ((n, 3) m, their own positions; ``None`` if not known)."""

    team: UavTeam
    dt: float
    start: np.ndarray | None = None


@runtime_checkable
class Planner(Protocol):
    """Writes every UAV's desired motion from what the team knows.

    ``step(params, state, signals) -> int``, once per control step while the planner is in
    charge; ``signals`` a :class:`~tetherlift.contracts.PlannerSignals`:

    * ``signals.obs`` (:class:`~tetherlift.contracts.ObservationArrays`) and ``signals.est``
      (:class:`~tetherlift.contracts.EstimateArrays`, the cables' tension estimates): read
      only;
    * ``signals.ref`` (:class:`~tetherlift.contracts.ReferenceArrays`): on the planner's
      first step it holds the reference the planner takes over (the desired positions at
      rest); the step writes the desired position, velocity, acceleration and jerk (and yaw)
      of this step;
    * ``signals.report`` (:class:`~tetherlift.contracts.PlannerReport`): costs, payload
      estimate, route progress for the log.

    It returns 0, or ``LoopStatus.REPLAN`` to ask for a route: the compiled batch stops after
    the step and the host calls :meth:`replan` before it goes on.

    ``notices`` lists what the set-up adapted or warns about; :meth:`waypoints_flown` the
    points (m) it flew to before the target (for ``metrics.json``).
    """

    params: Any
    state: Any
    step: Callable[..., int]
    notices: list[str]

    def replan(self, observation) -> None:
        """Called when a step returned REPLAN (``observation``: the packed one)."""

    def waypoints_flown(self) -> list[list[float]]:
        """The waypoints flown before the target, m."""


@runtime_checkable
class Controller(Protocol):
    """Estimates the cable tensions and turns a reference into each UAV's commands.

    ``step(params, state, signals) -> int``, once per control step; ``signals`` a
    :class:`~tetherlift.contracts.ControllerSignals`: reads ``obs`` and ``ref``; writes the
    tension estimates ``est`` the planner reads next, the commands ``cmd``
    (:class:`~tetherlift.contracts.CommandArrays`) and the ``report``
    (:class:`~tetherlift.contracts.ControllerReport`). Returns 0, or
    ``LoopStatus.CONTROL_NONFINITE`` when its inputs or its commands are not finite (the loop
    then stops).

    ``notices`` lists warnings (for example gain conditions not met); ``margins`` the
    :class:`~tetherlift.control.gains.ConditionMargins` of its gains, or None.
    """

    params: Any
    state: Any
    step: Callable[..., int]
    notices: list[str]
    margins: Any


def plugin_buffer(plugin, name: str, factory: Callable[[], Any]):
    """The signal buffer ``name`` a plug-in publishes (a planner's ``report``; a controller's
    ``estimates``, ``commands``, ``report``) or, when it publishes none, a fresh one from
    ``factory``. A plug-in that keeps its outputs in its state hands the loop views of them,
    so the loop copies nothing."""
    buffer = getattr(plugin, name, None)
    return factory() if buffer is None else buffer


STEP_ARGUMENTS = 3  # (params, state, signals) of every step


def _methods(protocol) -> list[str]:
    """The methods a protocol asks for (its attributes are its annotations)."""
    return [k for k, v in vars(protocol).items() if callable(v) and not k.startswith("_")]


def check_plugin(plugin, role: str) -> None:
    """A ConfigError naming what ``plugin`` lacks to be a ``role`` ("planner" or
    "controller"; :class:`Planner`, :class:`Controller`): checked when it is built, before
    anything flies. Its ``step`` must take the step's arguments (a numba function's Python
    signature is read through ``py_func``)."""
    protocol = Planner if role == "planner" else Controller
    name = type(plugin).__name__
    methods = _methods(protocol)
    missing = [m for m in [*protocol.__annotations__, *methods] if not hasattr(plugin, m)]
    if missing:
        raise ConfigError(
            f"{role}: {name} is not a {role}: it has no {', '.join(missing)} (see "
            f"tetherlift.plugins.{protocol.__name__})"
        )
    for method in ("step", *methods):
        if not callable(getattr(plugin, method)):
            raise ConfigError(f"{role}: {name}.{method} is not callable")
    step = getattr(plugin.step, "py_func", plugin.step)
    try:
        inspect.signature(step).bind(*range(STEP_ARGUMENTS))
    except TypeError:
        raise ConfigError(
            f"{role}: {name}.step{inspect.signature(step)} cannot take the arguments "
            f"(params, state, signals) of a {role}'s step (see "
            f"tetherlift.plugins.{protocol.__name__})"
        ) from None
    except ValueError:
        pass  # a builtin without a signature: the loop's own call will tell

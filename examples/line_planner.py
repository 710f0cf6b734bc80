"""A planner of your own in one file: the formation flies straight at the target, rigidly.

Fly it with ``tetherlift run examples/line-planner.yaml --allow-code`` (the scenario names
it ``kind: "line_planner:LinePlanner"``: code, imported from the scenario file's folder only
when you allow it), or from Python with ``ClosedLoop(sim, planner=LinePlanner)``. Installed
as a package, it can register a name instead (an entry point in ``tetherlift.planners``).

A planner is a class built from a :class:`~tetherlift.plugins.PlannerContext` and its own
fields (validated by ``Config``), with ``params`` and ``state`` (named tuples of numbers and
arrays) and a ``step`` that writes the reference of one control step; see
:mod:`tetherlift.plugins`. Decorated with ``@njit`` the step is compiled into the loop;
without it the same loop runs it as plain Python. A compiled step must not allocate (no
array expressions such as ``obs.target - state.centroid``): the loop runs without numba's
memory manager, which would make every step several times slower; keep scratch arrays in the
state.
"""

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from pydantic import BaseModel, Field


class LineParams(NamedTuple):
    dt: float  # s, the control step
    speed: float  # m/s, cruise speed of the formation
    knee: float  # m, it slows down linearly inside this distance of the target


class LineState(NamedTuple):
    started: np.ndarray  # (1,) bool
    offset: np.ndarray  # (n, 3) m, each UAV's place in the formation about its centroid
    centroid: np.ndarray  # (3,) m, the desired centroid


@njit(cache=True)
def line_step(params, state, signals):
    """Move the desired centroid towards the target at ``speed`` (slowing in the knee);
    ``signals`` are tetherlift.contracts.PlannerSignals. Returns 0: no route is needed."""
    obs, ref = signals.obs, signals.ref
    n = ref.pos.shape[0]
    if not state.started[0]:
        for a in range(3):
            state.centroid[a] = 0.0
            for i in range(n):
                state.centroid[a] += ref.pos[i, a] / n
        for i in range(n):
            for a in range(3):
                state.offset[i, a] = ref.pos[i, a] - state.centroid[a]
        state.started[0] = True
    distance = 0.0
    for a in range(3):
        gap = obs.target[a] - state.centroid[a]
        distance += gap * gap
    distance = math.sqrt(distance)
    speed = params.speed * min(1.0, distance / params.knee)
    for a in range(3):
        gap = obs.target[a] - state.centroid[a]
        velocity = speed * gap / distance if distance > 1e-9 else 0.0
        state.centroid[a] += params.dt * velocity
        for i in range(n):
            ref.pos[i, a] = state.centroid[a] + state.offset[i, a]
            ref.vel[i, a] = velocity
            ref.acc[i, a] = 0.0
            ref.jerk[i, a] = 0.0
    return 0


class LinePlanner:
    """Straight at the target, the start formation held rigid."""

    class Config(BaseModel):
        speed_m_s: float = Field(1.0, gt=0.0)
        knee_m: float = Field(3.0, gt=0.0)

    step = staticmethod(line_step)

    def __init__(self, context, speed_m_s: float = 1.0, knee_m: float = 3.0):
        n = context.start.shape[0]
        self.params = LineParams(context.dt, speed_m_s, knee_m)
        self.state = LineState(np.zeros(1, dtype=np.bool_), np.zeros((n, 3)), np.zeros(3))
        self.notices = []

    def replan(self, observation):
        """Never asked: this planner never returns REPLAN."""

    def waypoints_flown(self):
        return []

"""The paper's planner with a learned correction: what an environment's action drives.

Each control step the tension-balance planner (:func:`~tetherlift.plan.planner.plan_step`)
writes the reference; then every UAV's desired acceleration gets the action's offset
``a_i`` (m/s^2, world frame, held between environment steps), which is also integrated into
the planner's desired velocity, so the correction moves the desired formation and the
planner's potentials answer it as they would any disturbance. After the team lost UAVs
the planner flies the others (its rows are the loop's UAVs ``crew``), and each takes its own
row of the action: the action keeps one row per UAV of the mission.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from tetherlift.jit import kernel
from tetherlift.plan.planner import FormationPlanner, plan_step


class CorrectedParams(NamedTuple):
    inner: tuple  # the planner's PlannerParams
    dt: float  # s
    crew: np.ndarray  # (k,) int64, the row of ``offset`` of each of the planner's UAVs


class CorrectedState(NamedTuple):
    inner: tuple  # the planner's PlannerState
    offset: np.ndarray  # (n, 3) m/s^2, the correction of each UAV's desired acceleration


@kernel
def corrected_step(pp, ps, signals):
    """The planner's step, then the offsets added to the desired accelerations; returns the
    planner's status."""
    status = plan_step(pp.inner, ps.inner, signals)
    ref = signals.ref
    for i in range(ref.acc.shape[0]):
        row = pp.crew[i]
        for a in range(3):
            ref.acc[i, a] += ps.offset[row, a]
            ps.inner.vel[i, a] += pp.dt * ps.offset[row, a]
    return status


class CorrectedPlanner:
    """A :class:`~tetherlift.plugins.Planner`: the paper's planner plus ``offset`` (n, 3)
    m/s^2, one row per UAV of the mission, which the environment writes before each of its
    steps; ``crew`` (default: all) the rows the planner's UAVs take (its context's)."""

    step = staticmethod(corrected_step)

    def __init__(
        self,
        inner: FormationPlanner,
        offset: np.ndarray | None = None,
        crew: np.ndarray | None = None,
    ):
        self.inner = inner
        self.offset = np.zeros((inner.n, 3)) if offset is None else offset
        crew = np.arange(inner.n) if crew is None else crew
        self.crew = np.ascontiguousarray(crew, dtype=np.int64)
        if self.crew.shape != (inner.n,) or np.any(self.crew >= self.offset.shape[0]):
            raise ValueError(f"crew: {inner.n} rows of the {len(self.offset)} UAVs, got {crew}")
        self.params = CorrectedParams(inner.params, inner.params.dt, self.crew)
        self.state = CorrectedState(inner.state, self.offset)
        self.report = inner.report
        self.notices = inner.notices
        self.gains = inner.gains

    def replan(self, observation) -> None:
        """The inner planner routes."""
        self.inner.replan(observation)

    def waypoints_flown(self) -> list[list[float]]:
        """The inner planner's."""
        return self.inner.waypoints_flown()

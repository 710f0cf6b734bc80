"""``tetherlift/Transport-v0``: a Gymnasium environment over the compiled closed loop.

One environment step is ``control_steps`` control steps (10 ms by default) of the full loop:
truth simulator, motion capture, the paper's planner, the flight stack. The agent corrects the
planner: its action scales, per UAV, an offset of the desired acceleration
(:mod:`tetherlift.env.corrected`).

Action: ``Box(-1, 1, (n, 3))``, times ``max_offset_m_s2`` (default: the planner's own
acceleration limit), world frame, held over the environment step.

Observation: what the team knows, as one float64 vector (world frame, SI units), in order:
each UAV's position relative to the target (n x 3, m), its velocity (n x 3, m/s), its
estimated cable tension T^_i (n x 3, N); each cylinder's centre relative to the UAVs' centroid
(m x 2, m), its velocity (m x 2, m/s) and radius (m, m). Nothing of the payload or the cables
but the estimates.

Reward per step (documented, each term reported in ``info``):

    r = progress / (cruise x step) - spread_weight x spread^ - contact_penalty x contacts

``progress``: how much closer the UAVs' centroid came to the target (m), normalised by the
planner's cruise speed times the step (about 1 at cruise); ``spread^``: (max - min) / mean of
the estimated tension magnitudes (tension balance, as the team can see it); ``contacts``: how
many parts of the tethered system touch something at the step's end (UAV-cylinder, cable-
cylinder, payload-cylinder, UAV-UAV; the simulator's truth: a training signal, not an input).

Episodes end (``terminated``) when the centroid settles within the scenario's tolerance of
the target, or when the simulation diverges (reward ``-contact_penalty``, ``info["diverged"]``);
they are truncated at the scenario's duration. ``reset`` rebuilds the mission and flies the
scripted part (take-off and hold) before the first step; its observation is the team's view
then (where it starts, with nothing flown), and the first reward's progress is measured
from it.
``reset(seed=...)`` seeds the mission's sensor noise and wind gusts (the scenario's
``sensors.seed``, drawn from the environment's generator): the same seed flies the same
noise, another seed other noise; a scenario with neither flies the same whatever the seed.
"""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces

from tetherlift.binding import bind
from tetherlift.contracts import LoopStatus
from tetherlift.env.corrected import CorrectedPlanner
from tetherlift.env.readout import DISTANCE, readout, set_offset
from tetherlift.errors import ConfigError
from tetherlift.runlog import make_log
from tetherlift.scenarios.config import Scenario, load_scenario
from tetherlift.scenarios.mission import build_loop
from tetherlift.scenarios.phases import plan_start_s
from tetherlift.vehicles import GRAVITY_M_S2

NEVER = np.iinfo(np.int64).max // 2  # a log interval no run reaches


class TransportEnv(gymnasium.Env):
    """The team carries the payload to the target; the agent corrects the paper's planner.

    Parameters
    ----------
    scenario : a :class:`~tetherlift.scenarios.config.Scenario`, a scenario file or a
        built-in name (its planner must be ``tension-balance``).
    control_steps : control steps per environment step (10: 10 ms at 1 kHz).
    max_offset_m_s2 : the largest acceleration offset an action asks (default: the
        planner's acceleration limit).
    spread_weight, contact_penalty : reward weights (see the module docstring).
    render_mode : ``"rgb_array"``: :meth:`render` gives the plan view the animation draws
        (the truth, for people to look at), or None.
    """

    metadata = {"render_modes": ["rgb_array"]}  # noqa: RUF012 (gymnasium's class attribute)

    def __init__(
        self,
        scenario: Scenario | str = "paper-sim-4uav",
        control_steps: int = 10,
        max_offset_m_s2: float | None = None,
        spread_weight: float = 1.0,
        contact_penalty: float = 10.0,
        render_mode: str | None = None,
    ):
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ConfigError(f"render_mode: rgb_array or None, got {render_mode!r}")
        self.render_mode = render_mode
        self.scenario = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
        if self.scenario.planner.kind != "tension-balance":
            raise ConfigError(
                f"planner.kind: the environment corrects the tension-balance planner, got "
                f"{self.scenario.planner.kind!r}"
            )
        if int(control_steps) < 1:
            raise ConfigError(f"control_steps: must be >= 1, got {control_steps}")
        self.control_steps = int(control_steps)
        self.spread_weight = float(spread_weight)
        self.contact_penalty = float(contact_penalty)
        self.n = len(self.scenario.uavs)
        self.m = len(self.scenario.obstacles)
        self._max_offset = max_offset_m_s2
        self.action_space = spaces.Box(-1.0, 1.0, (self.n, 3), dtype=np.float32)
        size = 9 * self.n + 5 * self.m
        self.observation_space = spaces.Box(-np.inf, np.inf, (size,), dtype=np.float64)
        self.loop = None
        self._view = None
        self.metadata = {
            **self.metadata,
            "render_fps": 1.0 / (self.scenario.dt * self.control_steps),
        }

    @property
    def episode_steps(self) -> int:
        """The most environment steps an episode has: the scenario's duration after the
        scripted part, in steps of ``control_steps`` (the registered environment's
        ``TimeLimit``)."""
        dt = self.scenario.dt
        start = round(plan_start_s(self.scenario) / dt)
        return -(-(round(self.scenario.duration / dt) - start) // self.control_steps)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.planner = None
        sensors = self.scenario.sensors.model_copy(
            update={"seed": int(self.np_random.integers(0, 2**32))}
        )
        scenario = self.scenario.model_copy(update={"sensors": sensors})

        def wrap(planner):
            self.planner = CorrectedPlanner(planner)
            return self.planner

        self.loop = build_loop(scenario, wrap_planner=wrap)
        start_step = self.loop.plan_start_step
        dt = self.scenario.dt
        if start_step > 0:
            self.loop.run(start_step * dt, log_every=NEVER)
        else:  # nothing flown yet: the team's view is where it starts, at rest
            self.loop.signals.obs.uav_pos[:] = self.loop.base
        total = round(self.scenario.duration / dt)
        self._end_step = total
        self._advance = self.loop.bound(make_log(1, self.n, self.m), NEVER, total - start_step)
        limit = self.planner.gains.max_accel_m_s2
        self.max_offset = float(limit if self._max_offset is None else self._max_offset)
        self._cruise_step = self.planner.gains.approach_speed_m_s * dt * self.control_steps
        signals, st = self.loop.signals, self.loop.sim.live_state
        self._state = st
        self._vector = np.zeros(self.observation_space.shape)
        self._terms = np.zeros(4)
        radius = np.asarray(self.loop.sim.team.body_radius, dtype=float)
        self._read = bind((signals.obs, signals.cable, st, radius, self._vector, self._terms))
        readout(self._read)
        self._previous = self._terms[DISTANCE]
        return self._vector.copy(), {"time_s": float(st.time[0])}

    def render(self):
        """The plan view now as an (H, W, 3) uint8 image (``render_mode="rgb_array"``), else
        None."""
        if self.render_mode is None or self.loop is None:
            return None
        import matplotlib.pyplot as plt
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        from tetherlift.analysis.animation import PlanView

        st = self._state
        if self._view is None:
            sc = self.scenario
            points = [*np.asarray(sc.uavs)[:, :2], np.asarray(sc.goal)[:2]]
            points += [np.asarray(w)[:2] for w in sc.waypoints]
            points += [st.obstacle_center[k] for k in range(self.m)]
            reach = max([float(np.max(sc.cables.lengths)), *(o.radius for o in sc.obstacles)])
            low = np.min(points, axis=0) - reach - 1.0
            high = np.max(points, axis=0) + reach + 1.0
            figure = plt.Figure(figsize=(6, 6), dpi=80)
            FigureCanvasAgg(figure)
            weight = self.loop.sim.payload.mass * GRAVITY_M_S2
            self._view = (figure, PlanView(figure.add_subplot(), sc, low, high, weight))
        figure, view = self._view
        touching = st.uav_clearance.min(axis=1) < 0.0 if self.m else np.zeros(self.n, bool)
        view.draw(
            float(st.time[0]),
            st.uav_pos[:, :2],
            st.payload_pos[:2],
            st.obstacle_center,
            np.linalg.norm(st.tension, axis=1),
            st.cable_cut,
            st.uav_pos[touching, :2],
        )
        figure.canvas.draw()
        return np.asarray(figure.canvas.buffer_rgba())[..., :3].copy()

    def step(self, action):
        if self.loop is None:
            raise RuntimeError("step before reset")
        set_offset(np.ascontiguousarray(action), self.planner.offset, self.max_offset)
        st = self._state
        goal_step = min(int(st.step[0]) + self.control_steps, self._end_step)
        status = self._advance(goal_step - int(st.step[0]))
        while status == LoopStatus.REPLAN:
            self.planner.replan(self.loop.signals.obs)
            status = self._advance(goal_step - int(st.step[0]))
        time_s = float(st.time[0])
        readout(self._read)
        if status not in (LoopStatus.OK, LoopStatus.REPLAN):
            info = {"time_s": time_s, "diverged": f"loop status {int(status)} at t = {time_s} s"}
            return self._vector.copy(), -self.contact_penalty, True, False, info
        distance, spread, contacts, speed = self._terms.tolist()
        progress = (self._previous - distance) / self._cruise_step
        self._previous = distance
        reward = progress - self.spread_weight * spread - self.contact_penalty * contacts
        reached = distance <= self.scenario.target_tolerance and speed <= self.scenario.settle_speed
        truncated = int(st.step[0]) >= self._end_step and not reached
        info = {
            "time_s": time_s,
            "progress": progress,
            "spread_est": spread,
            "contacts": int(contacts),
            "distance_m": distance,
        }
        return self._vector.copy(), float(reward), bool(reached), bool(truncated), info

"""``tetherlift/Transport-v0``: a Gymnasium environment over the compiled closed loop.

Made with a scenario, it flies that mission every episode; made without one, each ``reset``
draws a mission from the generator (:func:`~tetherlift.scenarios.generate.random_scenario`:
team class, layout and fault drawn, or chosen at ``make`` or in ``reset``'s ``options``),
the same mission for the same seed.

One environment step is ``control_steps`` control steps (10 ms by default) of the full loop:
truth simulator, motion capture, the paper's planner, the flight stack. The agent corrects the
planner: its action scales, per UAV, an offset of the desired acceleration
(:mod:`tetherlift.env.corrected`).

Action: ``Box(-1, 1, (n, 3))``, times ``max_offset_m_s2`` (default: the planner's own
acceleration limit), world frame, held over the environment step.

Observation: what the team knows, as one float64 vector (world frame, SI units), in order:
each UAV's position relative to the target (n x 3, m), its velocity (n x 3, m/s), its
estimated cable tension T^_i (n x 3, N); each cylinder's centre relative to the UAVs' centroid
(m x 2, m), its velocity (m x 2, m/s) and radius (m, m), for m cylinder slots (a scenario's
cylinders, or ``max_obstacles`` for generated missions, the slots past a mission's cylinders
zeros). Nothing of the payload or the cables but the estimates.

Reward per step (documented, each term reported in ``info``):

    r = progress / (cruise x step) - spread_weight x spread^ - contact_penalty x contacts

``progress``: how much closer the UAVs' centroid came to the target (m), normalised by the
planner's cruise speed times the step (about 1 at cruise); ``spread^``: (max - min) / mean of
the estimated tension magnitudes (tension balance, as the team can see it); ``contacts``: how
many parts of the tethered system touch something at the step's end (UAV-cylinder, cable-
cylinder, payload-cylinder, UAV-UAV; the simulator's truth: a training signal, not an input).

Episodes end (``terminated``) when the centroid settles within the scenario's tolerance of
the target, or when the simulation diverges (reward ``-contact_penalty``, ``info["diverged"]``
naming what stopped being finite and when, :func:`~tetherlift.loop.status.status_message`);
they are truncated at the scenario's duration. A UAV the team calls lost does not end the
episode: the team re-forms without it as in every runner
(:meth:`~tetherlift.loop.ClosedLoop.respond`), the lost UAV's row of the action no longer
acts, and the step's ``info["losses"]`` lists each new call
(``"UAV 3 lost: cable released (called at 29.12 s)"``). ``reset`` rebuilds the mission and flies the
scripted part (take-off and hold) before the first step; its observation is the team's view
then (where it starts, with nothing flown), and the first reward's progress is measured
from it.
``reset(seed=...)`` seeds the mission drawn (without a scenario) and its sensor noise and
wind gusts (the mission's ``sensors.seed``, drawn from the environment's generator): the same
seed flies the same, another seed another mission and other noise; a scenario with neither
noise nor gusts flies the same whatever the seed.
"""

from __future__ import annotations

from pathlib import Path

import gymnasium
import numpy as np
from gymnasium import spaces
from numba.typed import List

from tetherlift.binding import bind
from tetherlift.contracts import STATUS_OK
from tetherlift.env.corrected import CorrectedPlanner
from tetherlift.env.readout import (
    CONTACTS,
    DISTANCE,
    SPREAD,
    TIME,
    EpisodeRows,
    ReadArguments,
    apply_actions,
    make_rows,
    readout,
    score,
)
from tetherlift.errors import ConfigError
from tetherlift.loop.status import ANSWERED, status_message
from tetherlift.runlog import make_log
from tetherlift.scenarios.config import Scenario, load_scenario
from tetherlift.scenarios.generate import random_scenario
from tetherlift.scenarios.mission import build_loop
from tetherlift.scenarios.phases import plan_start_s
from tetherlift.scenarios.yamlfile import scenario_yaml
from tetherlift.vehicles import GRAVITY_M_S2

NEVER = np.iinfo(np.int64).max // 2  # a log interval no run reaches
NONE = np.zeros(1, dtype=np.bool_)  # no environment skipped


class TransportEnv(gymnasium.Env):
    """The team carries the payload to the target; the agent corrects the paper's planner.

    Parameters
    ----------
    scenario : a :class:`~tetherlift.scenarios.config.Scenario`, a scenario file or a
        built-in name (its planner must be ``tension-balance``); or None: each
        :meth:`reset` draws a mission from the generator
        (:func:`~tetherlift.scenarios.generate.random_scenario`), the same one for the same
        seed.
    team_class, layout, fault : the generator's choices (None: drawn with the mission, as
        the generator does; ``fault`` default none); :meth:`reset`'s ``options`` may
        override each for one episode. Only without a scenario (a scenario's environment
        ignores ``options``).
    uav_count : the generated teams' size (default 4): the spaces have a fixed size.
    max_obstacles : the cylinder slots of a generated mission's observation (default 8, the
        generator's most); slots past the mission's cylinders are zeros (radius 0).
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
        scenario: Scenario | str | None = None,
        control_steps: int = 10,
        max_offset_m_s2: float | None = None,
        spread_weight: float = 1.0,
        contact_penalty: float = 10.0,
        render_mode: str | None = None,
        team_class: str | None = None,
        layout: str | None = None,
        fault: str = "none",
        uav_count: int = 4,
        max_obstacles: int = 8,
    ):
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ConfigError(f"render_mode: rgb_array or None, got {render_mode!r}")
        self.render_mode = render_mode
        self.draws = {"team_class": team_class, "layout": layout, "fault": fault}
        self.uav_count = int(uav_count)
        if scenario is None:
            self.scenario = None
            self.mission = self._draw(0, {})  # the generator's step and team size
            slots = int(max_obstacles)
        else:
            if (team_class, layout, fault) != (None, None, "none"):
                raise ConfigError("team_class, layout, fault: only without a scenario")
            self.scenario = load_scenario(scenario) if isinstance(scenario, str) else scenario
            _check_planner(self.scenario)
            self.mission = self.scenario
            slots = len(self.scenario.obstacles)
        if int(control_steps) < 1:
            raise ConfigError(f"control_steps: must be >= 1, got {control_steps}")
        self.control_steps = int(control_steps)
        self.spread_weight = float(spread_weight)
        self.contact_penalty = float(contact_penalty)
        self.n = len(self.mission.uavs)
        self.m = slots  # cylinder slots in the observation
        self._max_offset = max_offset_m_s2
        self.action_space = spaces.Box(-1.0, 1.0, (self.n, 3), dtype=np.float32)
        size = 9 * self.n + 5 * self.m
        self.observation_space = spaces.Box(-np.inf, np.inf, (size,), dtype=np.float64)
        self.loop = None
        self._view = None
        self.output_into(make_rows(1, size), 0)
        self._steps = np.zeros(1, dtype=np.int64)  # the control steps an apply asks for
        self.offset = np.zeros((self.n, 3))  # m/s^2, the correction of every UAV, all episodes
        self.metadata = {
            **self.metadata,
            "render_fps": 1.0 / (self.mission.dt * self.control_steps),
        }

    def _draw(self, seed: int, options: dict) -> Scenario:
        """The generator's mission for ``seed`` with the environment's draws, ``options``'
        ``team_class``, ``layout`` and ``fault`` overriding them (other keys are not the
        environment's: ignored, as Gymnasium's environments ignore options they do not
        use)."""
        draws = {**self.draws, **{k: v for k, v in options.items() if k in self.draws}}
        mission = random_scenario(seed, uav_count=self.uav_count, **draws)
        _check_planner(mission)
        return mission

    @property
    def episode_steps(self) -> int:
        """The most environment steps an episode of this mission has: its duration after the
        scripted part, in steps of ``control_steps`` (the registered environment's
        ``TimeLimit`` for a scenario; a generated mission truncates itself at its own)."""
        dt = self.mission.dt
        start = round(plan_start_s(self.mission) / dt)
        return -(-(round(self.mission.duration / dt) - start) // self.control_steps)

    def output_into(self, rows: EpisodeRows, row: int) -> None:
        """From the next :meth:`reset` on, read and score this environment in row ``row`` of
        ``rows`` (a batch's, the vector environment's; by default a row of its own)."""
        self._rows, self._row = rows, int(row)
        self._scored = bind(rows)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.planner = None
        if self.scenario is None:
            self.mission = self._draw(int(self.np_random.integers(0, 2**31)), options or {})
            self._view = None  # another mission, another plan view
            if len(self.mission.obstacles) > self.m:
                raise ConfigError(
                    f"max_obstacles: the mission has {len(self.mission.obstacles)} cylinders, "
                    f"more than the observation's {self.m} slots"
                )
        sensors = self.mission.sensors.model_copy(
            update={"seed": int(self.np_random.integers(0, 2**32))}
        )
        scenario = self.mission.model_copy(update={"sensors": sensors})
        self.flown = scenario  # what this episode flies: write_scenario gives it as a file

        def wrap(planner, context):  # again for the planner of a re-formed team
            self.planner = CorrectedPlanner(planner, self.offset, context.crew)
            return self.planner

        self.offset[:] = 0.0
        self.loop = build_loop(scenario, wrap_planner=wrap)
        self._losses_told = 0
        start_step = self.loop.plan_start_step
        dt = self.mission.dt
        if start_step > 0:
            self.loop.run(start_step * dt, log_every=NEVER)
        else:  # nothing flown yet: the team's view is where it starts, at rest
            self.loop.signals.obs.uav_pos[:] = self.loop.base
        total = round(self.mission.duration / dt)
        self._log = make_log(1, self.n, len(self.mission.obstacles))  # never written (NEVER)
        self._bind()
        limit = self.planner.gains.max_accel_m_s2
        self.max_offset = float(limit if self._max_offset is None else self._max_offset)
        rows, k = self._rows, self._row
        rows.max_offset[k] = self.max_offset
        self._offsets = List([self.offset])
        rows.cruise_step[k] = self.planner.gains.approach_speed_m_s * dt * self.control_steps
        rows.end_step[k] = total
        rows.tolerance[k] = self.mission.target_tolerance
        rows.settle[k] = self.mission.settle_speed
        st = self.loop.sim.live_state
        self._state = st
        readout(self.read)
        rows.previous[k] = rows.terms[k, DISTANCE]
        return rows.observation[k].copy(), {"time_s": float(st.time[0])}

    def write_scenario(self, path) -> None:
        """The mission of this episode (drawn and seeded as :meth:`reset` flew it) as a
        scenario file at ``path``: ``tetherlift run`` of it flies what a zero action flies."""
        Path(path).write_text(scenario_yaml(self.flown))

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
            sc = self.mission
            points = [*np.asarray(sc.uavs)[:, :2], np.asarray(sc.goal)[:2]]
            points += [np.asarray(w)[:2] for w in sc.waypoints]
            points += list(st.obstacle_center)  # the mission's cylinders
            reach = max([float(np.max(sc.cables.lengths)), *(o.radius for o in sc.obstacles)])
            low = np.min(points, axis=0) - reach - 1.0
            high = np.max(points, axis=0) + reach + 1.0
            figure = plt.Figure(figsize=(6, 6), dpi=80)
            FigureCanvasAgg(figure)
            weight = self.loop.sim.payload.mass * GRAVITY_M_S2
            self._view = (figure, PlanView(figure.add_subplot(), sc, low, high, weight))
        figure, view = self._view
        cylinders = st.uav_clearance.shape[1]  # the mission's, not the observation's slots
        touching = st.uav_clearance.min(axis=1) < 0.0 if cylinders else np.zeros(self.n, bool)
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

    def _bind(self) -> None:
        """The loop's arguments, and what the readout reads, bound (again, after the team
        re-formed) for the rest of the mission."""
        loop, k = self.loop, self._row
        total = round(self.mission.duration / self.mission.dt)
        left = total - int(loop.sim.live_state.step[0])
        self.bound = loop.bound_arguments(self._log, max(left, 0))
        radius = np.asarray(loop.sim.team.body_radius, dtype=float)
        self.read = bind(
            ReadArguments(
                obs=loop.signals.obs,
                est=loop.signals.cable,
                truth=loop.sim.live_state,
                body_radius=radius,
                crew=loop.crew,
                scratch=np.zeros((2, 3)),
                vector=self._rows.observation[k],
                terms=self._rows.terms[k],
            )
        )

    def _advance(self, n_steps: int) -> int:
        return self.loop.run_bound(self.bound, NEVER, n_steps)

    def step(self, action):
        if self.loop is None:
            raise RuntimeError("step before reset")
        return self.conclude(self._advance(self.apply(action)))

    def apply(self, action) -> int:
        """The first half of :meth:`step`: set the correction from ``action`` and return how
        many control steps the environment step runs (for the vector environment, which runs
        them for many environments in one call, then calls :meth:`conclude`)."""
        actions = np.ascontiguousarray(action).reshape(1, self.n, 3)
        steps, k = self._steps, self._row
        apply_actions(self._scored, self._offsets, actions, k, self.control_steps, NONE, steps)
        return int(steps[0])

    def route_on(self, status: int) -> int:
        """After the loop ran with ``status``: while it is one the team's stack answers (a
        route asked for, a UAV called lost), let the loop answer it
        (:meth:`~tetherlift.loop.ClosedLoop.respond`) and run on to the step's end; returns
        the last status."""
        while status in ANSWERED:
            revision = self.loop.revision
            self.loop.respond(status)
            if self.loop.revision != revision:
                self._bind()
            status = self._advance(self._rows.goal_step[self._row] - int(self._state.step[0]))
        return status

    def new_losses(self) -> list[str]:
        """The loss calls since the last time this was asked (each as
        :func:`~tetherlift.loop.status.loss_message` words it)."""
        events = self.loop.events
        told, self._losses_told = self._losses_told, len(events)
        return [text for _, text in events[told:]]

    def conclude(self, status: int):
        """The second half of :meth:`step`, after the loop ran with ``status``: route on
        (:meth:`route_on`), read the observation and score it; returns ``(observation,
        reward, terminated, truncated, info)``."""
        rows, k = self._rows, self._row
        rows.status[k] = self.route_on(status)
        readout(self.read)
        score(self._scored, self.spread_weight, self.contact_penalty)
        return rows.observation[k].copy(), *self.outcome(k)

    def outcome(self, k: int) -> tuple[float, bool, bool, dict]:
        """Row ``k``'s reward, terminated, truncated and info, as scored."""
        rows = self._rows
        t = rows.terms[k].tolist()
        if int(rows.status[k]) != STATUS_OK:  # an IntEnum against numpy costs 5 us
            info = {"time_s": t[TIME], "diverged": status_message(rows.status[k], t[TIME])}
        else:
            info = {
                "time_s": t[TIME],
                "progress": float(rows.progress[k]),
                "spread_est": t[SPREAD],
                "contacts": int(t[CONTACTS]),
                "distance_m": t[DISTANCE],
            }
        if len(self.loop.events) > self._losses_told:
            info["losses"] = self.new_losses()
        return float(rows.reward[k]), bool(rows.terminated[k]), bool(rows.truncated[k]), info


def _check_planner(scenario: Scenario) -> None:
    if scenario.planner.kind != "tension-balance":
        raise ConfigError(
            f"planner.kind: the environment corrects the tension-balance planner, got "
            f"{scenario.planner.kind!r}"
        )

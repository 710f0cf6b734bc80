"""``tetherlift/Transport-v0`` batched: B missions stepped in one compiled call.

``gymnasium.make_vec("tetherlift/Transport-v0", num_envs=B,
vectorization_mode="vector_entry_point")`` gives a :class:`TransportVectorEnv`. Its B
environments are :class:`~tetherlift.env.transport.TransportEnv` s: the same observation,
action, reward, episode ends and seeds as B single environments in Gymnasium's
``SyncVectorEnv`` (a test compares them step by step), but one ``step`` sets every action,
then runs every environment's ten control steps in one call of the generated loop's
``run_batch`` (:mod:`tetherlift.loop.compiled`), a ``prange`` over the environments that
numba spreads over the cores with the GIL released, then reads every observation back.

Episodes restart as Gymnasium 1.x's vector environments do by default (``AutoresetMode.
NEXT_STEP``): the step after an environment's episode ended resets it, returns its first
observation with reward 0, and ignores its action. ``reset(seed=s)`` seeds environment k
with ``s + k`` (a list seeds each); later resets draw from each environment's own generator.
Every mission draws its noise from streams of its own (:mod:`tetherlift.sim.random_stream`),
so a batch flies the same whatever the threads' order.

The threads are numba's (``NUMBA_NUM_THREADS``, default one per core).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numba.typed import List

from tetherlift.binding import bind
from tetherlift.contracts import STATUS_OK
from tetherlift.env.readout import (
    CONTACTS,
    DISTANCE,
    SPREAD,
    TIME,
    apply_actions,
    make_rows,
    readout_all,
    score,
)
from tetherlift.env.transport import NEVER, TransportEnv
from tetherlift.errors import ConfigError
from tetherlift.loop.status import ANSWERED, status_message


class TransportVectorEnv(VectorEnv):
    """``num_envs`` :class:`TransportEnv` s of the same options, stepped together.

    Parameters
    ----------
    num_envs : how many environments.
    max_episode_steps : accepted from ``make_vec`` and checked: each episode already ends at
        its scenario's duration (``episode_steps``), as the single environment's
        ``TimeLimit`` does.
    options : those of :class:`TransportEnv` (one scenario for all).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}  # noqa: RUF012

    def __init__(self, num_envs: int = 8, max_episode_steps: int | None = None, **options):
        if int(num_envs) < 1:
            raise ConfigError(f"num_envs: must be >= 1, got {num_envs}")
        if options.get("render_mode") is not None:
            raise ConfigError("render_mode: the vector environment renders nothing")
        self.num_envs = int(num_envs)
        self.envs = [TransportEnv(**options) for _ in range(self.num_envs)]
        first = self.envs[0]
        if max_episode_steps is not None and int(max_episode_steps) != first.episode_steps:
            raise ConfigError(
                f"max_episode_steps: episodes end at the scenario's duration, "
                f"{first.episode_steps} steps, got {max_episode_steps}"
            )
        self.single_observation_space = first.observation_space
        self.single_action_space = first.action_space
        self.observation_space = batch_space(first.observation_space, self.num_envs)
        self.action_space = batch_space(first.action_space, self.num_envs)
        self.metadata = {**self.metadata, "render_fps": first.metadata["render_fps"]}
        self.render_mode = None
        self._rows = make_rows(self.num_envs, first.observation_space.shape[0])
        self._scored = bind(self._rows)
        for k, env in enumerate(self.envs):
            env.output_into(self._rows, k)
        self._bounds = self._reads = self._offsets = None
        self._steps = np.zeros(self.num_envs, dtype=np.int64)
        self._ended = np.zeros(self.num_envs, dtype=np.bool_)

    def reset(self, *, seed: int | Sequence[int] | None = None, options: dict | None = None):
        if seed is None:
            seeds = [None] * self.num_envs
        elif isinstance(seed, int | np.integer):
            seeds = [int(seed) + k for k in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ConfigError(f"seed: {self.num_envs} seeds, one per environment, got {seeds}")
        infos: dict = {}
        for k, env in enumerate(self.envs):
            _, info = env.reset(seed=seeds[k], options=options)
            infos = self._add_info(infos, info, k)
        self._bounds = List([env.bound for env in self.envs])
        self._reads = List([env.read for env in self.envs])
        self._offsets = List([env.offset for env in self.envs])
        self._ended[:] = False
        return self._rows.observation.copy(), infos

    def step(self, actions):
        if self._bounds is None:
            raise RuntimeError("step before reset")
        actions = np.ascontiguousarray(actions).reshape(self.action_space.shape)
        rows, restart, first = self._rows, self._ended, self.envs[0]
        steps = self._steps
        apply_actions(self._scored, self._offsets, actions, 0, first.control_steps, restart, steps)
        first.loop.run_batch(self._bounds, NEVER, steps, rows.status)
        for k in np.flatnonzero(np.isin(rows.status, list(ANSWERED))):
            env = self.envs[k]
            rows.status[k] = env.route_on(rows.status[k])
            self._bounds[k], self._reads[k] = env.bound, env.read  # new if the team re-formed
        readout_all(self._reads)
        score(self._scored, first.spread_weight, first.contact_penalty)
        infos = self._infos(~restart)
        for k in np.flatnonzero(restart):  # Gymnasium's next-step autoreset
            _, info = self.envs[k].reset()
            infos = self._add_info(infos, info, k)
            env = self.envs[k]
            self._bounds[k], self._reads[k], self._offsets[k] = env.bound, env.read, env.offset
            rows.reward[k] = 0.0
            rows.terminated[k] = rows.truncated[k] = False
        self._ended = rows.terminated | rows.truncated
        return (
            rows.observation.copy(),
            rows.reward.copy(),
            rows.terminated.copy(),
            rows.truncated.copy(),
            infos,
        )

    def _infos(self, stepped: np.ndarray) -> dict:
        """The step's infos as Gymnasium batches them (each key an array, ``_key`` the mask
        of the environments that have it): those of :meth:`TransportEnv.step` for the
        environments ``stepped``, the time alone for those that restart."""
        rows = self._rows
        t = rows.terms
        diverged = stepped & (rows.status != STATUS_OK)
        scored = stepped & ~diverged
        infos = {"time_s": t[:, TIME].copy(), "_time_s": np.ones(self.num_envs, dtype=np.bool_)}
        values = {
            "progress": rows.progress,
            "spread_est": t[:, SPREAD],
            "contacts": t[:, CONTACTS].astype(np.int64),
            "distance_m": t[:, DISTANCE],
        }
        for key, value in values.items() if scored.any() else ():
            infos[key], infos[f"_{key}"] = np.where(scored, value, 0), scored.copy()
        if diverged.any():
            messages = np.full(self.num_envs, None, dtype=object)
            for k in np.flatnonzero(diverged):
                messages[k] = status_message(rows.status[k], t[k, TIME])
            infos["diverged"], infos["_diverged"] = messages, diverged
        told = {k: self.envs[k].new_losses() for k in np.flatnonzero(stepped)}
        told = {k: calls for k, calls in told.items() if calls}
        if told:
            losses = np.full(self.num_envs, None, dtype=object)
            for k, calls in told.items():
                losses[k] = calls
            infos["losses"] = losses
            infos["_losses"] = np.isin(np.arange(self.num_envs), list(told))
        return infos


def make_transport_vector(num_envs: int = 8, **options) -> TransportVectorEnv:
    """The registered vector entry point of ``tetherlift/Transport-v0``."""
    return TransportVectorEnv(num_envs, **options)

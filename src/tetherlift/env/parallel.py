"""The PettingZoo form of ``tetherlift/Transport-v0``: one agent per UAV.

Agents are named ``uav_1`` ... ``uav_n``, numbered from 1 as the scenario file, the logs
and the metrics number UAVs. Agent i's action is its
own row of :class:`~tetherlift.env.transport.TransportEnv`'s action (``Box(-1, 1, (3,))``);
its observation is what it knows of itself, its own position relative to the target (m),
velocity (m/s) and estimated cable tension (N), followed by the team's view every agent
shares: the UAVs' centroid relative to the target (m) and the cylinders (as in the
single-agent observation). Every agent gets the team's reward; all end together.
"""

from __future__ import annotations

import functools

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from tetherlift.env.transport import TransportEnv


class TransportParallelEnv(ParallelEnv):
    """One agent per UAV over :class:`TransportEnv` (same parameters)."""

    metadata = {"render_modes": [], "name": "tetherlift_transport_v0"}  # noqa: RUF012

    def __init__(self, scenario=None, **options):
        self.team = TransportEnv(scenario, **options)
        n, m = self.team.n, self.team.m
        self.possible_agents = [f"uav_{i + 1}" for i in range(n)]
        self.agents = []
        self._size = 9 + 3 + 5 * m

    @functools.cache  # noqa: B019 (one space object per agent, as PettingZoo asks)
    def observation_space(self, agent):
        return spaces.Box(-np.inf, np.inf, (self._size,), dtype=np.float64)

    @functools.cache  # noqa: B019
    def action_space(self, agent):
        return spaces.Box(-1.0, 1.0, (3,), dtype=np.float32)

    def _split(self, vector: np.ndarray) -> dict:
        n = self.team.n
        own = vector[: 9 * n].reshape(3, n, 3)  # positions, velocities, tensions
        centroid = own[0].mean(axis=0)
        shared = np.concatenate([centroid, vector[9 * n :]])
        return {
            agent: np.concatenate([own[0, i], own[1, i], own[2, i], shared])
            for i, agent in enumerate(self.possible_agents)
        }

    def reset(self, seed=None, options=None):
        vector, info = self.team.reset(seed=seed, options=options)
        self.agents = list(self.possible_agents)
        return self._split(vector), {agent: dict(info) for agent in self.agents}

    def step(self, actions):
        joint = np.zeros((self.team.n, 3), dtype=np.float32)
        for i, agent in enumerate(self.possible_agents):
            if agent in actions:
                joint[i] = actions[agent]
        vector, reward, terminated, truncated, info = self.team.step(joint)
        agents = self.agents
        observations = self._split(vector)
        result = (
            {a: observations[a] for a in agents},
            {a: reward for a in agents},
            {a: terminated for a in agents},
            {a: truncated for a in agents},
            {a: dict(info) for a in agents},
        )
        if terminated or truncated:
            self.agents = []
        return result

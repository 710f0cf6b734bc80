"""Learning environments over the compiled closed loop (the ``learn`` extra).

``import tetherlift.env`` registers ``tetherlift/Transport-v0`` with Gymnasium
(:class:`~tetherlift.env.transport.TransportEnv` in a ``TimeLimit`` of its scenario's
duration, :func:`make_transport`) and its vector form
(:class:`~tetherlift.env.vector.TransportVectorEnv`, ``gymnasium.make_vec(...,
vectorization_mode="vector_entry_point")``); :class:`~tetherlift.env.parallel.
TransportParallelEnv` is the PettingZoo form, one agent per UAV.
"""

import gymnasium
from gymnasium.wrappers import TimeLimit

from tetherlift.env.parallel import TransportParallelEnv
from tetherlift.env.transport import TransportEnv
from tetherlift.env.vector import TransportVectorEnv, make_transport_vector

ENV_ID = "tetherlift/Transport-v0"


def make_transport(**options) -> TimeLimit | TransportEnv:
    """The registered environment: a :class:`TransportEnv` of these options, limited to its
    scenario's duration (``episode_steps``); without a scenario, each generated mission
    truncates itself at its own duration (they differ), with no ``TimeLimit``."""
    env = TransportEnv(**options)
    if env.scenario is None:
        return env
    return TimeLimit(env, max_episode_steps=env.episode_steps)


if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID,
        entry_point="tetherlift.env:make_transport",
        vector_entry_point="tetherlift.env:make_transport_vector",
    )

__all__ = [
    "ENV_ID",
    "TransportEnv",
    "TransportParallelEnv",
    "TransportVectorEnv",
    "make_transport",
    "make_transport_vector",
]

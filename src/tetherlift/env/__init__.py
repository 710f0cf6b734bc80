"""Learning environments over the compiled closed loop (the ``learn`` extra).

``import tetherlift.env`` registers ``tetherlift/Transport-v0`` with Gymnasium
(:class:`~tetherlift.env.transport.TransportEnv`); :class:`~tetherlift.env.parallel.
TransportParallelEnv` is the PettingZoo form, one agent per UAV.
"""

import gymnasium

from tetherlift.env.parallel import TransportParallelEnv
from tetherlift.env.transport import TransportEnv

ENV_ID = "tetherlift/Transport-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="tetherlift.env.transport:TransportEnv")

__all__ = ["ENV_ID", "TransportEnv", "TransportParallelEnv"]

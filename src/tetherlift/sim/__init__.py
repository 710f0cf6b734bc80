"""The coupled truth simulator of the team, the cables and the payload.

This subpackage is the only part of tetherlift that knows the payload's mass and state and
the cables' lengths. Everything that flies the team reads the simulator through the
observation types of the flight stack, never through this package.

Quick start::

    sim = Simulator(UavTeam.build(4, mass=4.0), Payload(6.0),
                    Cables.build([7.68, 7.55, 9.84, 8.66]),
                    uav_positions=[[5, 3, 5], [4, -4, 5], [-6, -6, 5], [-1, 7, 5]],
                    payload_position=[0, 0, 0])
    state = sim.step(thrust, torque, external_force=None)
"""

from tetherlift.sim.params import (
    AttitudeModel,
    CableModel,
    Cables,
    Cylinder,
    Faults,
    Ground,
    Payload,
    RigidPayload,
    Wind,
)
from tetherlift.sim.simulator import Simulator
from tetherlift.sim.state import PayloadContact, TrueState
from tetherlift.vehicles import GRAVITY_M_S2, UavTeam

__all__ = [
    "GRAVITY_M_S2",
    "AttitudeModel",
    "CableModel",
    "Cables",
    "Cylinder",
    "Faults",
    "Ground",
    "Payload",
    "PayloadContact",
    "RigidPayload",
    "Simulator",
    "TrueState",
    "UavTeam",
    "Wind",
]

"""The simulator alone, with no planner or controller: four UAVs hold a 6 kg payload.

``hover_thrust()`` gives each level UAV its weight plus its cable's share of the payload's,
so the team neither sinks nor climbs at first; a PD law on each UAV's own position (an
external force, as a test rig would push) keeps it where it started while the cables settle.
The true tensions then carry the payload's weight.

    python examples/simulator_alone.py
"""

import numpy as np

from tetherlift.sim import GRAVITY_M_S2, Cables, Cylinder, Payload, Simulator, UavTeam

sim = Simulator(
    UavTeam.build(4, mass=4.0),
    Payload(6.0),
    Cables.build([7.68, 7.55, 9.84, 8.66]),
    uav_positions=[[5, 3, 5], [4, -4, 5], [-6, -6, 5], [-1, 7, 5]],
    payload_position=None,  # hang it at rest
    obstacles=[Cylinder.build([8, 10], 1.5, velocity=[-0.5, 0])],
)
for notice in sim.notices:
    print("note:", notice)
start = sim.state.uav_pos
thrust, torque = sim.hover_thrust(), np.zeros((4, 3))
for _ in range(50):  # 5 s in 0.1 s blocks, each block one compiled loop
    state = sim.state
    push = -400.0 * (state.uav_pos - start) - 80.0 * state.uav_vel
    state = sim.advance(100, thrust, torque, push)
lift = state.tension[:, 2].sum()
print(
    f"t = {state.time:.1f} s: the cables lift {lift:.2f} N of the payload's "
    f"{6.0 * GRAVITY_M_S2:.2f} N; payload at {np.round(state.payload_pos, 3)} m"
)

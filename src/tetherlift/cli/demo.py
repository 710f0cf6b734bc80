"""``tetherlift demo``: a short open-loop run of the truth simulator on the paper's team.

The paper's Section V team (4 UAVs of 4 kg, a 6 kg payload, cables 7.68, 7.55, 9.84 and
8.66 m, the payload at the origin) flies open loop: every UAV holds a level attitude and a
constant thrust equal to its weight plus a quarter of the payload's, so the unequal cable
geometry makes the team drift and the payload swing. It prints a summary of what happened.
"""

from __future__ import annotations

import time

import numpy as np

from tetherlift.sim import GRAVITY_M_S2, Cables, Cylinder, Payload, Simulator, UavTeam

PAPER_UAV_POSITIONS_M = [[5.0, 3.0, 5.0], [4.0, -4.0, 5.0], [-6.0, -6.0, 5.0], [-1.0, 7.0, 5.0]]
PAPER_CABLE_LENGTHS_M = [7.68, 7.55, 9.84, 8.66]


def run(duration_s: float = 5.0) -> int:
    """Run the demo and print its summary. Returns the exit code."""
    payload_mass = 6.0
    sim = Simulator(
        UavTeam.build(4, mass=4.0),
        Payload(payload_mass),
        Cables.build(PAPER_CABLE_LENGTHS_M),
        uav_positions=PAPER_UAV_POSITIONS_M,
        payload_position=[0.0, 0.0, 0.0],
        obstacles=[Cylinder.build([8.0, 10.0], 1.5, velocity=[-0.5, 0.0], name="obstacles[0]")],
    )
    for notice in sim.notices:
        print(f"note: {notice}")
    thrust = sim.hover_thrust() + payload_mass * GRAVITY_M_S2 / sim.n
    steps = round(duration_s / sim.dt)
    min_clearance = np.inf
    t0 = time.perf_counter()
    state = sim.state
    chunk = 100
    for _ in range(steps // chunk):
        state = sim.advance(chunk, thrust)
        min_clearance = min(min_clearance, float(state.uav_obstacle_clearance.min()))
    wall = time.perf_counter() - t0
    tension = state.tension_magnitude
    print(
        f"open-loop demo: {sim.n} UAVs, {duration_s:.1f} s simulated in {wall:.2f} s "
        f"({wall / steps * 1e6:.1f} us/step, real-time factor {duration_s / wall:.0f}x)"
    )
    print(f"  payload position  [m]   {np.round(state.payload_position, 3).tolist()}")
    print(f"  payload velocity  [m/s] {np.round(state.payload_velocity, 3).tolist()}")
    print(
        f"  cable tensions    [N]   {np.round(tension, 2).tolist()}  "
        f"(weight {payload_mass * GRAVITY_M_S2:.2f} N)"
    )
    print(f"  cables taut             {state.cable_taut.astype(int).tolist()}")
    print(f"  slack-to-taut impacts   {state.slack_to_taut_events}")
    print(f"  min UAV-obstacle clearance [m] {min_clearance:.3f}")
    return 0

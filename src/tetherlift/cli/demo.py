"""``tetherlift demo``: the paper's team flown by the flight stack, payload unknown to it.

The paper's Section V team (4 UAVs of 4 kg, a 6 kg payload, cables 7.68, 7.55, 9.84 and
8.66 m, the payload at the origin) holds its start formation, then translates it rigidly
towards the paper's target (12, 70) m at 1.5 m/s and stops. The flight stack (tension
observer, position and attitude laws) reads motion capture only. The demo prints the
tracking error, the true and estimated tensions, and how fast it ran.
"""

from __future__ import annotations

import time

import numpy as np

from tetherlift.errors import ConfigError
from tetherlift.loop import ClosedLoop
from tetherlift.plan.scripted import FormationTranslation
from tetherlift.sim import GRAVITY_M_S2, Cables, Payload, Simulator, UavTeam

PAPER_UAV_POSITIONS_M = [[5.0, 3.0, 5.0], [4.0, -4.0, 5.0], [-6.0, -6.0, 5.0], [-1.0, 7.0, 5.0]]
PAPER_CABLE_LENGTHS_M = [7.68, 7.55, 9.84, 8.66]
PAYLOAD_KG = 6.0


def run(duration_s: float | None = None) -> int:
    """Run the demo and print its summary. Returns the exit code."""
    sim = Simulator(
        UavTeam.build(4, mass=4.0),
        Payload(PAYLOAD_KG),
        Cables.build(PAPER_CABLE_LENGTHS_M),
        uav_positions=PAPER_UAV_POSITIONS_M,
        payload_position=[0.0, 0.0, 0.0],
    )
    for notice in sim.notices:
        print(f"note: {notice}")
    motion = FormationTranslation(
        direction=(12.0, 70.0, 0.0), distance_m=30.0, speed_m_s=1.5, ramp_s=4.0, start_s=5.0
    )
    duration_s = motion.end_s + 5.0 if duration_s is None else duration_s
    if not 0.0 < duration_s <= 3600.0:
        raise ConfigError(f"--duration: must be > 0 and at most 3600 s, got {duration_s}")
    loop = ClosedLoop(sim, reference=motion)
    t0 = time.perf_counter()
    log = loop.run(duration_s, log_every=10)
    wall = time.perf_counter() - t0
    steps = round(duration_s / sim.dt)
    error = np.linalg.norm(log.uav_pos - log.ref_pos, axis=2)
    after = log.time > 3.0
    estimate_error = log.tension_est - log.tension
    weight = PAYLOAD_KG * GRAVITY_M_S2
    print(
        f"closed-loop demo: {sim.n} UAVs, {duration_s:.1f} s simulated in {wall:.2f} s "
        f"({wall / steps * 1e6:.1f} us/step, real-time factor {duration_s / wall:.0f}x; "
        "the first run includes compilation)"
    )
    print(f"  formation moved [m]           {np.round(log.ref_pos[-1, 0] - log.ref_pos[0, 0], 2)}")
    print(f"  tracking error, RMS after 3 s  {np.sqrt(np.mean(error[after] ** 2)):.3f} m")
    print(f"  tracking error, final          {error[-1].max():.4f} m")
    estimate_rms = float(np.sqrt(np.mean(estimate_error[after] ** 2)))
    print(
        f"  tension estimate error, RMS after 3 s {estimate_rms:.3f} N "
        f"({100 * estimate_rms / weight:.2f} % of the payload weight)"
    )
    print(f"  true tensions      [N] {np.round(np.linalg.norm(log.tension[-1], axis=1), 2)}")
    print(f"  estimated tensions [N] {np.round(np.linalg.norm(log.tension_est[-1], axis=1), 2)}")
    lift = log.tension_est[-1, :, 2].sum() / GRAVITY_M_S2
    print(f"  payload mass inferred from the estimates {lift:.3f} kg (true {PAYLOAD_KG} kg)")
    saturated = int(log.saturated.any(axis=(1, 2)).sum())
    print(f"  logged steps with a thrust, tilt or torque limit active: {saturated}")
    return 0

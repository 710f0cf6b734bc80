"""The same mission flown over MAVLink and by ``tetherlift run``: is the team over the link the
team that was verified in simulation?

Each generated mission (:func:`~tetherlift.scenarios.generate.random_scenario`) is flown
twice: by :func:`~tetherlift.scenarios.mission.fly`, as ``tetherlift run`` flies it, and by
the :class:`~tetherlift.mavlink.bridge.Bridge` against a
:class:`~tetherlift.mavlink.sitl.SimulatedFleet` of the same truth, lock-stepped on
loopback (a bridge tick, then the fleet advances a setpoint period: what ``tetherlift fly``
against ``tetherlift sitl`` does, without the wall clock). The bridge flies the team's
stack at its setpoint rate (100 Hz) through the vehicles' own attitude loops, the run at
the control rate (1 kHz) on the simulator directly; the study compares what a user judges a
flight by: the outcome, contacts, the final true tension spread (from the truth's log on
both sides) and the loss calls.

``python -m tetherlift.studies.link_parity [FAULT:SEED ...]`` prints one JSON row a
mission (default: a wind and a cable-release mission on two seeds each).
"""

from __future__ import annotations

import json
import sys
import time

from tetherlift.analysis.metrics import compute_metrics
from tetherlift.mavlink.bridge import Bridge, Phase
from tetherlift.mavlink.sitl import SimulatedFleet
from tetherlift.mavlink.team_link import TeamLink
from tetherlift.mavlink.wire import free_base_port
from tetherlift.scenarios.generate import random_scenario
from tetherlift.scenarios.mission import build_simulator, fly

RATE_HZ = 100.0  # setpoints per second, tetherlift fly's default
MISSIONS = ("wind:1", "wind:2", "cable_release:1", "cable_release:2")
COMPARED = ("outcome", "reached_target", "collisions", "cables_cut", "tension_spread_final")


def fly_over_link(scenario, rate_hz: float = RATE_HZ, after_s: float = 10.0):
    """Fly ``scenario`` through the bridge against a simulated fleet of its truth,
    lock-stepped, until the bridge holds or is done (at most the mission and ``after_s``
    more); returns the bridge's metrics (the team's own view) and the truth's metrics (as
    ``tetherlift sitl --out`` writes them)."""
    base = free_base_port(len(scenario.uavs))
    fleet = SimulatedFleet(build_simulator(scenario), base_port=base)
    link = TeamLink(len(scenario.uavs), base_port=base, clock=lambda: fleet.time_s)
    started = time.perf_counter()
    try:
        bridge = Bridge(scenario, link, rate_hz=rate_hz)
        for _ in range(round((scenario.duration + after_s) * rate_hz)):
            bridge.tick()
            fleet.advance(1.0 / rate_hz)
            if bridge.done or bridge.phase == Phase.HOLDING:
                break
        return bridge.metrics(), fleet.truth_metrics(scenario, time.perf_counter() - started)
    finally:
        fleet.close()
        link.close()


def compare(fault: str, seed: int) -> dict:
    """One generated mission with ``fault`` on ``seed``, flown both ways: the compared
    metrics of each, the loss calls of each (a flight's on its own clock, which starts at the
    arming) and the relative difference of the final tension spreads."""
    scenario = random_scenario(seed, fault=fault)
    flown = fly(scenario)
    run = compute_metrics(flown.log, scenario, flown.wall_time_s)
    flight, truth = fly_over_link(scenario)
    spread_run, spread_link = run["tension_spread_final"], truth["tension_spread_final"]
    return {
        "fault": fault,
        "seed": seed,
        "n_uavs": len(scenario.uavs),
        "run": {key: run[key] for key in COMPARED},
        "link": {key: truth[key] for key in COMPARED},
        "same_outcome": run["outcome"] == truth["outcome"],
        "spread_difference": abs(spread_link - spread_run) / max(spread_run, 1e-12),
        "run_lost": run["uavs_lost"],
        "link_lost": flight["uavs_lost"],
        "link_reached_target_est": flight["reached_target_est"],
    }


def main(argv: list[str]) -> int:
    for mission in argv or MISSIONS:
        fault, _, seed = mission.partition(":")
        print(json.dumps(compare(fault, int(seed or 0))), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

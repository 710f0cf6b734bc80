"""``tetherlift sitl SCENARIO``: the scenario's truth simulator served as n MAVLink vehicles.

Vehicle i (from 1) is system i on UDP ``--host``:``--base-port + i - 1`` and behaves as a PX4
vehicle in offboard (:mod:`tetherlift.mavlink.sitl`); with ``--vision-timeout`` it has a
position only while external vision arrives. It runs in real time until
``--duration`` seconds have passed, or until Ctrl+C or SIGTERM; the commanders' events
(arming, modes, failsafes) are printed as they happen, one line each.
"""

from __future__ import annotations

import json
import signal
import time
from pathlib import Path

from tetherlift.errors import ConfigError
from tetherlift.outputs import owned_dir, write_text_atomic
from tetherlift.scenarios.config import load_scenario
from tetherlift.scenarios.mission import build_simulator


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt


def run(
    scenario_name: str,
    base_port: int = 14540,
    host: str = "127.0.0.1",
    duration_s: float | None = None,
    latency_s: float = 0.0,
    jitter_s: float = 0.0,
    loss: float = 0.0,
    vision_timeout_s: float | None = None,
    out: str | None = None,
) -> int:
    """Serve the fleet; returns 0 when the duration ends or it is interrupted. With ``out``,
    the truth's ``metrics.json`` (the same fields as ``tetherlift run`` writes, judged on the
    truth alone: contacts by kind, the target reached, the true tensions) is written there
    when it stops."""
    from tetherlift.mavlink.sitl import LinkQuality, SimulatedFleet

    if duration_s is not None and not duration_s > 0.0:
        raise ConfigError(f"--duration: must be > 0 s, got {duration_s}")
    scenario = load_scenario(scenario_name)
    floor = 0.0 if scenario.ground is None else scenario.ground.height
    quality = LinkQuality(latency_s=latency_s, jitter_s=jitter_s, loss=loss)
    fleet = SimulatedFleet(
        build_simulator(scenario),
        base_port,
        host,
        quality,
        floor_height_m=floor,
        vision_timeout_s=vision_timeout_s,
    )
    fleet.advance(fleet.sim.dt)  # compiled (or loaded) before the clock starts
    started = time.perf_counter()
    last = [len(v.commander.events) for v in fleet.vehicles]

    def report() -> bool:
        for i, vehicle in enumerate(fleet.vehicles):
            for event in vehicle.commander.events[last[i] :]:
                print(f"vehicle {i + 1}: {event}", flush=True)
            last[i] = len(vehicle.commander.events)
        return False

    ports = f"{base_port}-{base_port + fleet.sim.n - 1}"
    print(f"tetherlift: {fleet.sim.n} vehicles on udp {host}:{ports} (Ctrl+C stops)", flush=True)
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        fleet.serve(duration_s, stop=report)
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, previous)
        report()
        fleet.close()
        if out is not None:
            _write_truth(fleet, scenario, Path(out), time.perf_counter() - started)
    return 0


def _write_truth(fleet, scenario, folder: Path, wall_s: float) -> None:
    """The truth's metrics.json of the flight served, in ``folder``."""
    metrics = fleet.truth_metrics(scenario, wall_s)
    if metrics is None:
        print("tetherlift: nothing flown, no metrics written", flush=True)
        return
    folder = owned_dir(folder)
    write_text_atomic(folder / "metrics.json", json.dumps(metrics, indent=2) + "\n")
    print(f"tetherlift: wrote {folder / 'metrics.json'}", flush=True)

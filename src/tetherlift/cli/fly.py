"""``tetherlift fly SCENARIO``: the scenario's team flown against MAVLink vehicles.

Vehicle i (from 1) is reached at ``--host``:``--base-port + i - 1`` (as ``tetherlift sitl``
serves them, and PX4's SITL numbers them). The bridge (:mod:`tetherlift.mavlink.bridge`)
connects, checks, arms in offboard, flies (``--setpoints``: attitude setpoints from the
team's own laws, or position setpoints for the vehicles' own position loops) for
``--duration`` seconds (default the scenario's) and then makes every vehicle hold and
land; Ctrl+C or SIGTERM does the same at once. ``metrics.json`` in ``--out`` gives the
events, the link's health and the tracking, ``fly_uavs.parquet`` every step of the flight
and ``fly_tracks.png`` its figure (:mod:`tetherlift.mavlink.flight_log`), ``--mcap`` also
``fly.mcap`` for Foxglove (:mod:`tetherlift.mavlink.flight_mcap`). ``--mocap`` forwards a
motion-capture system's rigid bodies to the vehicles as external vision
(:mod:`tetherlift.mavlink.mocap`).
"""

from __future__ import annotations

import json
import signal
from pathlib import Path

from tetherlift.analysis.figures import save_figure
from tetherlift.errors import ConfigError
from tetherlift.outputs import OutputLock, owned_dir, write_text_atomic
from tetherlift.scenarios.config import load_scenario


def run(
    scenario_name: str,
    base_port: int = 14540,
    host: str = "127.0.0.1",
    rate_hz: float = 100.0,
    duration_s: float | None = None,
    out: str | None = None,
    figures: bool = True,
    mcap: bool = False,
    setpoints: str = "attitude",
    mocap: str | None = None,
    mocap_options: list[str] = (),
    mocap_bodies: str | None = None,
    hover_thrust: str | None = None,
    link_timeout_s: float = 0.5,
) -> int:
    """Fly; returns 0 once every vehicle was told to land."""
    from tetherlift.mavlink.bridge import Bridge, Safety
    from tetherlift.mavlink.team_link import TeamLink

    if duration_s is not None and not duration_s > 0.0:
        raise ConfigError(f"--duration: must be > 0 s, got {duration_s}")
    if not link_timeout_s > 0.0:
        raise ConfigError(f"--link-timeout: must be > 0 s, got {link_timeout_s}")
    options = {}
    for option in mocap_options:
        key, sep, value = option.partition("=")
        if not (sep and key):
            raise ConfigError(f"--mocap-option: KEY=VALUE, got {option!r}")
        options[key] = value
    bodies = None if mocap_bodies is None else [b.strip() for b in mocap_bodies.split(",")]
    hover = None
    if hover_thrust is not None:
        try:
            hover = [float(h) for h in hover_thrust.split(",")]
        except ValueError:
            raise ConfigError(f"--hover-thrust: numbers in (0, 1), got {hover_thrust!r}") from None
    scenario = load_scenario(scenario_name)
    folder = owned_dir(Path(out) if out else Path("results") / f"{scenario.name}-fly")
    interrupted = []

    def interrupt(signum, frame) -> None:
        interrupted.append(signum)

    with OutputLock(folder):
        link = TeamLink(len(scenario.uavs), base_port, host)
        system = None
        if mocap is not None:
            from tetherlift.mavlink.mocap import MotionCaptureSystem

            system = MotionCaptureSystem(mocap, options, clock=link.clock)
        try:
            bridge = Bridge(
                scenario,
                link,
                rate_hz=rate_hz,
                duration_s=duration_s,
                setpoints=setpoints,
                mocap=system,
                mocap_bodies=bodies,
                hover_thrust=hover if hover is None or len(hover) > 1 else hover[0],
                safety=Safety(link_timeout_s=link_timeout_s),
            )
        except ConfigError:
            link.close()
            if system is not None:
                system.close()
            raise
        previous = {s: signal.signal(s, interrupt) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            bridge.run(stop=lambda: bool(interrupted))
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            link.close()
            if system is not None:
                system.close()
            metrics = bridge.metrics()
            write_text_atomic(folder / "metrics.json", json.dumps(metrics, indent=2) + "\n")
            if len(bridge.log):
                bridge.log.write(folder / "fly_uavs.parquet", scenario)
            if len(bridge.log) and figures:
                save_figure(bridge.log.figure(scenario), folder / "fly_tracks.png")
            if mcap:
                from tetherlift.mavlink.flight_mcap import write_flight_mcap

                write_flight_mcap(folder / "fly.mcap", bridge.log, bridge.record, scenario)
    for event in metrics["events"]:
        print(event)
    print(f"tetherlift: wrote {folder / 'metrics.json'}")
    return 0

"""The team flown over MAVLink against the simulated fleet, lock-stepped: it connects, arms
in offboard, flies the mission's start, and every vehicle holds and lands when a limit is
hit, a link is lost, or the flight ends."""

import json
import subprocess
import sys

import matplotlib.pyplot as plt
import numpy as np
import pyarrow.parquet as pq
import pytest

from tetherlift.analysis.metrics import compute_metrics, truth_metrics
from tetherlift.contracts import LoopStatus
from tetherlift.errors import ConfigError
from tetherlift.loop.stack import ANSWERED, STACK
from tetherlift.loop.status import status_message
from tetherlift.mavlink.bridge import Bridge, Phase, Safety
from tetherlift.mavlink.px4 import AutoMode, Flight, MainMode
from tetherlift.mavlink.sitl import SimulatedFleet
from tetherlift.mavlink.team_link import TeamLink
from tetherlift.scenarios.config import load_scenario
from tetherlift.scenarios.generate import random_scenario
from tetherlift.scenarios.mission import build_simulator, fly

from .conftest import free_ports, sitl_process

RATE_HZ = 100.0
ARMED_AT_S = 2.0  # s: a lock-stepped flight starts after 1.2 s of setpoints and the arming


def _pair(scenario, fleet_size=None, vision_timeout_s=None, **bridge):
    n = len(scenario.uavs) if fleet_size is None else fleet_size
    sim = build_simulator(scenario)
    base = free_ports(n)
    fleet = SimulatedFleet(sim, base_port=base, vision_timeout_s=vision_timeout_s)
    if fleet_size is not None:  # fewer vehicles than the team has
        for vehicle in fleet.vehicles[fleet_size:]:
            vehicle.link.close()
        fleet.vehicles = fleet.vehicles[:fleet_size]
    link = TeamLink(len(scenario.uavs), base_port=base, clock=lambda: fleet.time_s)
    if callable(bridge.get("mocap")):  # built on the fleet
        bridge["mocap"] = bridge["mocap"](fleet)
    return fleet, link, Bridge(scenario, link, rate_hz=RATE_HZ, **bridge)


def _fly(fleet, bridge, seconds, until=None):
    for _ in range(round(seconds * RATE_HZ)):
        bridge.tick()
        fleet.advance(1.0 / RATE_HZ)
        if bridge.done or (until is not None and until()):
            return


def _events(bridge):
    return [text for _, text in bridge.record.events]


@pytest.fixture
def scenario():
    return load_scenario("paper-sim-4uav")


def test_the_team_flies_towards_its_target_through_mavlink(scenario, tmp_path):
    fleet, link, bridge = _pair(scenario, duration_s=6.0, safety=Safety(hold_s=0.5))
    try:
        start = fleet.sim.live_state.uav_pos.mean(axis=0)
        _fly(fleet, bridge, 8.0, until=lambda: bridge.phase == Phase.HOLDING)
        assert all(
            v.commander.flight == Flight.OFFBOARD_ATTITUDE or v.commander.armed
            for v in fleet.vehicles
        )
        moved = fleet.sim.live_state.uav_pos.mean(axis=0) - start
        towards = np.array(scenario.goal) - start
        assert moved @ towards / np.linalg.norm(towards) > 2.0  # m along the way to the target
        errors = np.array(bridge.record.errors_m)  # each step's RMS over the team, m
        assert errors.max() < 0.5  # the release from the stands, the cables' load taken up
        settled = errors[-round(3.0 * RATE_HZ) :]
        assert np.sqrt(np.mean(settled**2)) < 0.05  # the last 3 s
        metrics = bridge.metrics()
        assert metrics["messages_lost"] == [0, 0, 0, 0]
        assert len(bridge.log) == len(bridge.record.errors_m)  # every flown step logged
        path = tmp_path / "fly_uavs.parquet"
        bridge.log.write(path, scenario)
        table = pq.read_table(path)
        x = np.array(table.column("x")).reshape(4, -1)  # vehicle by vehicle
        assert x[:, -1] == pytest.approx(bridge.obs.uav_pos[:, 0])
        figure = bridge.log.figure(scenario)
        plan, track = figure.axes
        drawn = [line.get_xdata() for line in plan.get_lines()[:8:2]]  # each vehicle's track
        assert np.array_equal(np.array(drawn), x)
        assert track.get_ylabel() == "tracking error [m]" and len(track.get_lines()) == 4
        assert len(plan.get_legend().get_texts()) <= 10
        plt.close(figure)
        assert metrics["control_period_p50_ms"] == pytest.approx(1e3 / RATE_HZ)
        _fly(fleet, bridge, 2.5)  # the landing confirmed by each heartbeat (1 Hz)
        assert bridge.done
        assert _events(bridge)[-3:] == [
            "holding: the mission's time is up",
            "landing",
            "done: every vehicle landing",
        ]
        assert all(
            v.commander.main == MainMode.AUTO and v.commander.sub == AutoMode.LAND
            for v in fleet.vehicles
        )
    finally:
        fleet.close()
        link.close()


def test_position_setpoints_fly_the_vehicles_own_loops_and_the_reported_thrust_finds_tensions(
    scenario,
):
    """With position setpoints no controller of the team's flies the vehicles: the planner's
    tension estimates come from the thrust they report, and match the cables' true tensions
    (the simulator's, read here only to check) while the team flies its route."""
    fleet, link, bridge = _pair(
        scenario, duration_s=6.0, safety=Safety(hold_s=0.5), setpoints="position"
    )
    try:
        start = fleet.sim.live_state.uav_pos.mean(axis=0)
        _fly(fleet, bridge, 4.0)
        assert bridge.phase == Phase.FLYING
        assert all(v.commander.flight == Flight.OFFBOARD_POSITION for v in fleet.vehicles)
        true = fleet.sim.live_state.tension  # (n, 3) N, payload towards each UAV
        error = np.linalg.norm(bridge.stack.signals.est.tension - true, axis=1)
        assert error.max() < 0.02 * np.linalg.norm(true, axis=1).min()
        _fly(fleet, bridge, 3.0, until=lambda: bridge.phase == Phase.HOLDING)
        moved = fleet.sim.live_state.uav_pos.mean(axis=0) - start
        towards = np.array(scenario.goal) - start
        assert moved @ towards / np.linalg.norm(towards) > 2.0  # m along the way
        settled = np.array(bridge.record.errors_m)[-round(3.0 * RATE_HZ) :]
        assert np.sqrt(np.mean(settled**2)) < 0.05  # m, the vehicles' loops on the reference
        thrust = np.array(bridge.log.rows["thrust"])[-1]  # N, as the vehicles reported it
        weights = fleet.sim.team.mass * 9.81
        assert np.all(thrust > weights)  # each carries its share of the payload
    finally:
        fleet.close()
        link.close()


def test_cylinders_on_waypoints_are_where_their_waypoints_put_them_on_the_flights_clock(
    scenario,
):
    """The mission's clock starts when the team is armed: a cylinder from (20, 10) at 0 s to
    (20, 30) at 10 s is told to the planner halfway between them 5 s into the flight."""
    from tetherlift.scenarios.parts import ObstacleSpec

    moving = ObstacleSpec(radius=1.0, waypoints=[(20.0, 10.0), (20.0, 30.0)], times=[0.0, 10.0])
    flown = scenario.model_copy(update={"obstacles": [*scenario.obstacles, moving]})
    fleet, link, bridge = _pair(flown, duration_s=20.0, safety=Safety(hold_s=0.5))
    try:
        _fly(fleet, bridge, 3.0)
        assert bridge.phase == Phase.FLYING
        t = bridge.obs.time[0]  # s since arming
        assert 0.5 < t < 3.0
        centre = np.array([20.0, 10.0]) + (np.array([20.0, 30.0]) - [20.0, 10.0]) * t / 10.0
        assert bridge.obs.obstacle_center[-1] == pytest.approx(centre, abs=1e-9)
        assert bridge.obs.obstacle_velocity[-1] == pytest.approx([0.0, 2.0], abs=1e-9)
        figure = bridge.log.figure(flown)  # drawn where each cylinder starts
        plt.close(figure)
    finally:
        fleet.close()
        link.close()


def test_a_vehicle_that_goes_silent_makes_the_whole_team_hold_then_land(scenario):
    fleet, link, bridge = _pair(scenario, safety=Safety(hold_s=0.5))
    try:
        _fly(fleet, bridge, 3.0)
        assert bridge.phase == Phase.FLYING
        fleet.vehicles[2].link.write = lambda data: None  # vehicle 3's radio dies
        _fly(fleet, bridge, 1.0, until=lambda: bridge.phase == Phase.HOLDING)
        assert "holding: link lost: vehicles [3] not heard for 0.5 s" in _events(bridge)
        for k, vehicle in enumerate(fleet.vehicles):
            assert vehicle.commander.flight == Flight.HOLD, k
        _fly(fleet, bridge, 5.0)  # the hold, then the landing asked until confirmed
        assert bridge.done
        assert _events(bridge)[-1] == "done: vehicles [3] never confirmed the landing"
        for k, vehicle in enumerate(fleet.vehicles):  # vehicle 3 still hears the team
            assert vehicle.commander.flight == Flight.LAND, k
    finally:
        fleet.close()
        link.close()


def test_a_vehicle_that_leaves_offboard_makes_the_team_hold(scenario):
    """A pilot's switch (or the vehicle's own failsafe) takes vehicle 2 out of offboard: the
    bridge sees it in its heartbeat and the whole team holds, then lands."""
    fleet, link, bridge = _pair(scenario, safety=Safety(hold_s=0.5))
    try:
        _fly(fleet, bridge, 3.0)
        assert bridge.phase == Phase.FLYING
        fleet.vehicles[1].commander.set_mode(fleet.time_s, MainMode.POSCTL)
        _fly(fleet, bridge, 1.5, until=lambda: bridge.phase == Phase.HOLDING)
        assert "holding: vehicles [2] left offboard (their own failsafe, or a pilot)" in _events(
            bridge
        )
    finally:
        fleet.close()
        link.close()


def test_the_bridges_own_speed_limit_stops_the_flight(scenario):
    fleet, link, bridge = _pair(scenario, safety=Safety(max_speed_m_s=0.3, hold_s=0.5))
    try:
        _fly(fleet, bridge, 20.0, until=lambda: bridge.phase == Phase.HOLDING)
        assert any(e.startswith("holding: speed limit: vehicles") for e in _events(bridge))
    finally:
        fleet.close()
        link.close()


def test_a_vehicle_that_never_answers_is_named_before_anything_is_armed(scenario):
    fleet, link, bridge = _pair(scenario, fleet_size=3)
    try:
        with pytest.raises(ConfigError, match=r"fly: vehicles \[4\] did not answer"):
            _fly(fleet, bridge, 12.0)
        assert not any(v.commander.armed for v in fleet.vehicles)
    finally:
        fleet.close()
        link.close()


def test_tetherlift_fly_against_tetherlift_sitl_writes_its_metrics(tmp_path):
    base = free_ports(4)
    served = tmp_path / "fleet"
    with sitl_process(base, 600.0, "--out", str(served)):
        fly = [sys.executable, "-m", "tetherlift", "fly", "paper-sim-4uav"]
        fly += ["--base-port", str(base), "--duration", "2", "--out", str(tmp_path), "--mcap"]
        done = subprocess.run(fly, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    truth = json.loads((served / "metrics.json").read_text())  # written when sitl stopped
    assert truth["collisions"] == 0 and truth["n_uavs"] == 4 and truth["duration_s"] > 2.0
    assert truth["estimator_rms_N"] is None and "tension_spread_final" in truth
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["uavs_lost"] == [] and len(metrics["tension_est_N"]) == 4
    events = [e.split(": ", 1)[1] for e in metrics["events"]]
    assert events[-3:] == [
        "holding: the mission's time is up",
        "landing",
        "done: every vehicle landing",
    ]
    assert "flying" in events and metrics["flying_s"] >= 2.0
    assert (tmp_path / "fly_tracks.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = pq.read_table(tmp_path / "fly_uavs.parquet")
    assert table.num_rows % 4 == 0 and table.num_rows >= 4 * 2.0 * RATE_HZ * 0.9
    assert table.schema.field("x").metadata[b"unit"] == b"m"
    assert set(table.column("uav").to_pylist()) == {1, 2, 3, 4}
    _check_flight_mcap(tmp_path / "fly.mcap", table, metrics)


def _check_flight_mcap(path, table, metrics):
    """fly.mcap holds every flown step, the same positions as fly_uavs.parquet, a scene per
    drawn step and every event of metrics.json, each channel valid against its schema."""
    import jsonschema
    from mcap.reader import make_reader

    messages = {}
    with open(path, "rb") as stream:
        for schema, channel, message in make_reader(stream).iter_messages(log_time_order=True):
            data = json.loads(message.data)
            jsonschema.validate(data, json.loads(schema.data))
            messages.setdefault(channel.topic, []).append((message.log_time, data))
    uavs = messages["/uavs"]
    assert len(uavs) == table.num_rows // 4
    x = np.array(table.column("x")).reshape(4, -1)  # vehicle by vehicle
    last = uavs[-1][1]["uavs"]
    assert [u["position_m"]["x"] for u in last] == pytest.approx(x[:, -1], rel=0, abs=0)
    times = [t for t, _ in uavs]
    assert times == sorted(times)
    flight_s = np.array(table.column("time")).reshape(4, -1)[0]
    assert (times[-1] - times[0]) * 1e-9 == pytest.approx(flight_s[-1] - flight_s[0], abs=1e-6)
    events = [m["message"] for _, m in messages["/events"]]
    assert events == [e.split(": ", 1)[1] for e in metrics["events"]]
    armed = next(t for t, m in messages["/events"] if m["message"] == "flying")
    assert abs(times[0] - armed) < 0.05e9  # the first flown step follows the arming
    scene = messages["/scene"][-1][1]
    ids = {e["id"] for e in scene["entities"]}
    assert {"uav1", "uav4", "ref1", "tension_est4", "obstacle1", "target"} <= ids
    assert not any(i.startswith(("payload", "cable")) for i in ids)  # the team has neither


class _RecordingLink(TeamLink):
    """A TeamLink over no network: vehicles that report standing at the scenario's start,
    every setpoint sent kept; its clock moves a setpoint period a tick."""

    def __init__(self, scenario):
        from tetherlift.mavlink.team_link import VehicleState
        from tetherlift.mavlink.wire import load_pymavlink

        _, self._mav = load_pymavlink("test")  # its numbers; no link is opened
        self.ticks = 0
        self.clock = lambda: self.ticks / RATE_HZ
        self.links = [None] * len(scenario.uavs)
        self.vehicles = [VehicleState() for _ in scenario.uavs]
        for vehicle, start in zip(self.vehicles, scenario.uavs, strict=True):
            vehicle.pos = np.array(start, dtype=float)
            vehicle.has_position = vehicle.has_attitude = vehicle.healthy = True
        self.sent = []

    def poll(self):
        self.ticks += 1

    def hello(self):
        pass

    def command(self, i, command, *params):
        pass

    def attitude(self, i, euler, normalised_thrust):
        self.sent.append((i, *euler, normalised_thrust))


class _ArmedLink(_RecordingLink):
    """A _RecordingLink whose vehicles are always heard and confirm offboard and arming; the
    test moves them."""

    def poll(self):
        super().poll()
        for vehicle in self.vehicles:
            vehicle.heard_s = vehicle.pose_s = self.clock()
            vehicle.armed, vehicle.mode = True, (int(MainMode.OFFBOARD), 0)


def test_the_geofence_holds_a_vehicle_beyond_where_the_team_goes_and_no_other():
    """A wide team (14 UAVs, its start formation's reach beyond the 5 m margin) arrived at the
    goal in its start formation is inside the fence; one vehicle beyond the formation's reach,
    the widest cylinder and the margin makes the team hold."""
    scenario = random_scenario(2, fault="wind")
    start = np.array(scenario.uavs, dtype=float)
    offsets = start - start.mean(axis=0)
    reach_m = float(np.max(np.linalg.norm(offsets[:, :2], axis=1)))
    widest_m = max((o.radius for o in scenario.obstacles), default=0.0)
    assert len(start) == 14 and reach_m > Safety().geofence_margin_m  # a fence the width matters to
    link = _ArmedLink(scenario)
    bridge = Bridge(scenario, link, rate_hz=RATE_HZ, safety=Safety(max_speed_m_s=1e9))
    for _ in range(300):
        bridge.tick()
        if bridge.phase == Phase.FLYING:
            break
    assert bridge.phase == Phase.FLYING
    goal = np.array(scenario.goal) + [0.0, 0.0, offsets[:, 2].max() + 1.0]
    far = int(np.argmax(np.linalg.norm(offsets[:, :2], axis=1)))  # its farthest UAV
    for vehicle, offset in zip(link.vehicles, offsets, strict=True):
        vehicle.pos = goal + offset  # the team at the goal, in its start formation
    for _ in range(10):
        bridge.tick()
    assert bridge.phase == Phase.FLYING, _events(bridge)
    corners = np.vstack([start, scenario.goal, *scenario.waypoints])
    edge_x = corners[:, 0].max() + reach_m + widest_m + Safety().geofence_margin_m  # m
    link.vehicles[far].pos = np.array([edge_x - 0.5, goal[1], goal[2]])
    bridge.tick()
    assert bridge.phase == Phase.FLYING, _events(bridge)
    link.vehicles[far].pos = np.array([edge_x + 0.5, goal[1], goal[2]])
    bridge.tick()
    assert bridge.phase == Phase.HOLDING
    assert _events(bridge)[-1] == f"holding: geofence: vehicles [{far + 1}] outside it"


TEAM_STATUSES = [(b.name, status) for b in STACK if b.side == "team" for status in b.statuses]


@pytest.mark.parametrize(
    ("box", "status"), TEAM_STATUSES, ids=[f"{b}-{s.name}" for b, s in TEAM_STATUSES]
)
def test_every_status_of_the_teams_boxes_is_answered_over_mavlink_as_the_stack_declares(
    box, status
):
    """The team's step returns one status in flight: the stack's answers (a route, a
    re-forming without the UAV called lost) fly on; any other holds every vehicle, the
    event naming what happened in words."""
    scenario = random_scenario(1, fault="cable_release", uav_count=4)
    link = _ArmedLink(scenario)
    bridge = Bridge(scenario, link, rate_hz=RATE_HZ)
    while bridge.phase != Phase.FLYING:
        bridge.tick()
    stack, routes = bridge.stack, []
    stack.planner.replan = routes.append
    team_step = stack.runner.run_team_bound

    def returns_once(bound, step, fly_controller):
        stack.runner = stack.runner._replace(run_team_bound=team_step)
        if status == LoopStatus.UAV_LOST:  # the monitor's call, as it makes it
            report = stack.monitor.state.report
            report.lost[2], report.cause[2], report.detected_at_s[2] = True, 1, 3.25
        team_step(bound, step, fly_controller)
        return int(status)

    stack.runner = stack.runner._replace(run_team_bound=returns_once)
    for _ in range(5):
        bridge.tick()
    answered = int(status) in ANSWERED
    assert bridge.phase == (Phase.FLYING if answered else Phase.HOLDING), _events(bridge)
    if status == LoopStatus.REPLAN:
        assert len(routes) == 1
    elif status == LoopStatus.UAV_LOST:
        assert stack.crew.active.tolist() == [0, 1, 3]
        assert _events(bridge)[-1] == (
            "UAV 3 lost: cable released (called at 3.25 s); the team flies on without it"
        )
    else:
        assert _events(bridge)[-1].startswith(f"holding: {status_message(int(status), 0.0)[:20]}")
        assert not any(c.isdigit() for c in _events(bridge)[-1].split(" at t = ")[0])


def test_the_bridge_reads_nothing_of_the_payload_or_the_cables(scenario):
    other = scenario.model_copy(
        update={
            "payload": scenario.payload.model_copy(update={"mass": 2.5 * scenario.payload.mass}),
            "cables": scenario.cables.model_copy(
                update={"lengths": [1.3 * x for x in scenario.cables.lengths]}
            ),
        }
    )
    sent = []
    for flown in (scenario, other):
        link = _RecordingLink(flown)
        bridge = Bridge(flown, link, rate_hz=RATE_HZ)
        for _ in range(50):
            bridge.tick()
        sent.append(link.sent)
    assert len(sent[0]) > 0
    assert sent[0] == sent[1]


def test_attitude_setpoints_thrust_is_calibrated_from_each_vehicles_hover_thrust(scenario):
    """At rest, before the cables pull, the controller asks each vehicle for its weight: the
    normalised thrust sent is then its hover thrust, whatever it was calibrated from."""
    hovers = [0.3, 0.45, 0.6, 0.5]
    link = _RecordingLink(scenario)
    bridge = Bridge(scenario, link, rate_hz=RATE_HZ, hover_thrust=hovers)
    while not link.sent:
        bridge.tick()
    first = sorted(link.sent[-4:])  # (vehicle, roll, pitch, yaw, thrust), the first setpoints
    assert [thrust for *_, thrust in first] == pytest.approx(hovers, rel=1e-9)
    with pytest.raises(ConfigError, match=r"one per vehicle \(4\), got 2"):
        Bridge(scenario, _RecordingLink(scenario), rate_hz=RATE_HZ, hover_thrust=[0.4, 0.5])


def test_a_vehicle_that_is_not_at_rest_is_named_and_nothing_is_armed(scenario):
    link = _RecordingLink(scenario)
    link.vehicles[1].vel = np.array([0.0, 0.5, 0.0])  # vehicle 2 drifts
    bridge = Bridge(scenario, link, rate_hz=RATE_HZ)
    with pytest.raises(ConfigError, match=r"fly: vehicles \[2\] never settled at rest"):
        for _ in range(round(12.0 * RATE_HZ)):
            bridge.tick()
    assert link.sent == [] and bridge.phase == Phase.CONNECTING


def _lines_into(stream, lines) -> None:
    """Every line of ``stream`` into the queue ``lines`` until it closes."""
    try:
        for line in stream:
            lines.put(line)
    except ValueError:  # closed under the thread
        pass


def test_sigterm_makes_tetherlift_fly_hold_then_land_and_still_write_its_metrics(tmp_path):
    import queue
    import signal
    import threading
    import time

    base = free_ports(4)
    with sitl_process(base) as server:
        fly = [sys.executable, "-m", "tetherlift", "fly", "paper-sim-4uav"]
        fly += ["--base-port", str(base), "--duration", "600", "--out", str(tmp_path)]
        fly += ["--link-timeout", "2"]  # two busy processes on a small machine may stall
        pilot = subprocess.Popen(fly, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            # the fleet prints its events; a thread hands them over as they come (select on
            # a buffered pipe misses lines already read into its buffer)
            lines = queue.Queue()
            threading.Thread(target=_lines_into, args=(server.stdout, lines), daemon=True).start()
            armed, deadline = 0, time.monotonic() + 120.0
            while armed < 4 and time.monotonic() < deadline:
                try:
                    line = lines.get(timeout=max(0.0, deadline - time.monotonic()))
                except queue.Empty:
                    break
                armed += line.rstrip().endswith(": armed")
            assert armed == 4, "the fleet was never armed"
            time.sleep(1.0)  # flying
            pilot.send_signal(signal.SIGTERM)
            _, err = pilot.communicate(timeout=60)
        finally:
            pilot.kill()
    assert pilot.returncode == 0, err
    events = [
        e.split(": ", 1)[1] for e in json.loads((tmp_path / "metrics.json").read_text())["events"]
    ]
    assert "flying" in events
    assert events[-3:] == ["holding: interrupted", "landing", "done: every vehicle landing"]


def test_a_cable_released_over_mavlink_is_called_as_in_a_simulated_run_and_the_team_re_forms():
    scenario = random_scenario(1, fault="cable_release", uav_count=4)
    fault = scenario.faults.uav_lost[0]
    flown = fly(scenario)  # the same mission, tetherlift run's way
    simulated = compute_metrics(flown.log, scenario, flown.wall_time_s)["uavs_lost"]
    fleet, link, bridge = _pair(
        scenario, duration_s=fault.at_s + 8.0, safety=Safety(hold_s=0.5, geofence_margin_m=20.0)
    )
    try:
        _fly(fleet, bridge, fault.at_s + 12.0, until=lambda: bridge.phase == Phase.HOLDING)
        metrics = bridge.metrics()
        truth = truth_metrics(fleet.truth_log(), scenario, 1.0)
    finally:
        fleet.close()
        link.close()
    [lost] = metrics["uavs_lost"]  # the same UAV, called for the same cause, as in the run
    assert (lost["uav"], lost["cause"]) == (simulated[0]["uav"], "cable") == (fault.uav, "cable")
    assert 0.0 < lost["detected_at_s"] + ARMED_AT_S - fault.at_s <= 7.0  # the flight's clock
    assert any(f"UAV {fault.uav} lost: cable released" in e for e in metrics["events"])
    assert bridge.stack.crew.active.tolist() == [i for i in range(4) if i != fault.uav - 1]
    assert truth["collisions"] == 0 and truth["tracking_rms_m"] is None  # the truth's own
    assert truth["cables_cut"] == 1

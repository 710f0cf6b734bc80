"""Motion capture forwarded to the vehicles as external vision: vehicles that need it have
no position and cannot be armed without it, fly on it, and land when it stops; the
motion-capture reader hands out each rigid body's pose as the system gives it."""

import numpy as np
import pytest

from tetherlift.errors import ConfigError
from tetherlift.mavlink.bridge import Phase, Safety
from tetherlift.mavlink.mocap import MocapPose, MotionCaptureSystem
from tetherlift.mavlink.px4 import Flight
from tetherlift.rotations import quat_from_euler
from tetherlift.scenarios.config import load_scenario

from .test_bridge import _events, _fly, _pair

VISION_TIMEOUT_S = 0.5


class TruthMocap:
    """Motion capture that sees the simulated vehicles where they are (the test's stand-in
    for a lab's system), bodies ``uav1``..; a body can be hidden."""

    def __init__(self, fleet):
        self.fleet = fleet
        self.hidden = set()

    def latest(self, name):
        i = int(name.removeprefix("uav")) - 1
        if name in self.hidden:
            return None
        st = self.fleet.sim.live_state
        quat = np.array(quat_from_euler(*st.euler[i]))
        return MocapPose(self.fleet.time_s, st.uav_pos[i].copy(), quat)

    def close(self):
        pass


@pytest.fixture
def scenario():
    return load_scenario("paper-sim-4uav")


def test_vehicles_that_need_vision_get_none_without_it_and_nothing_is_armed(scenario):
    fleet, link, bridge = _pair(scenario, vision_timeout_s=VISION_TIMEOUT_S)
    try:
        _fly(fleet, bridge, 1.0)
        assert bridge.phase == Phase.CONNECTING
        assert not any(v.has_position for v in link.vehicles)  # no LOCAL_POSITION_NED sent
        assert not any(v.commander.armed for v in fleet.vehicles)
    finally:
        fleet.close()
        link.close()


def test_forwarded_motion_capture_lets_vehicles_fly_and_its_loss_lands_them(scenario):
    fleet, link, bridge = _pair(
        scenario,
        vision_timeout_s=VISION_TIMEOUT_S,
        duration_s=20.0,
        safety=Safety(hold_s=0.5),
        mocap=TruthMocap,
    )
    try:
        _fly(fleet, bridge, 3.0)
        assert bridge.phase == Phase.FLYING
        for vehicle in fleet.vehicles:
            assert vehicle.commander.armed
            # the forwarded fix, turned to NED and back by the vehicle, is where it is
            assert vehicle.vision_error_m < 1e-5  # m (ODOMETRY carries float32)
        assert min(bridge.forwarded) >= 0.9 * 3.0 * 100.0  # a pose a setpoint tick
        bridge.mocap.hidden.add("uav2")  # its markers are lost
        _fly(fleet, bridge, 1.0, until=lambda: bridge.phase == Phase.HOLDING)
        assert "holding: motion capture lost: vehicles [2] not seen for 0.5 s" in _events(bridge)
        fleet.advance(VISION_TIMEOUT_S + 0.1)
        second = fleet.vehicles[1].commander
        assert second.flight == Flight.LAND
        assert any(e.endswith("position estimate lost, land") for e in second.events)
        assert bridge.metrics()["mocap_poses_forwarded"] == bridge.forwarded
    finally:
        fleet.close()
        link.close()


def test_a_rigid_body_never_seen_is_named_before_anything_is_armed(scenario):
    def blind(fleet):
        mocap = TruthMocap(fleet)
        mocap.hidden.add("uav3")
        return mocap

    fleet, link, bridge = _pair(scenario, mocap=blind)
    try:
        with pytest.raises(ConfigError, match=r"never saw the rigid bodies \['uav3'\]"):
            _fly(fleet, bridge, 11.0)
        assert not any(v.commander.armed for v in fleet.vehicles)
    finally:
        fleet.close()
        link.close()


def test_the_motion_capture_reader_hands_out_each_bodys_pose_as_the_system_gives_it():
    pytest.importorskip("motioncapture")
    bodies = "cf1(1.0,2.0,3.0,0.7071068,0.7071068,0,0);cf2(-1,0,0.5,1,0,0,0)"
    system = MotionCaptureSystem("mock", {"rigid_bodies": bodies})
    try:
        for _ in range(200):
            if system.latest("cf2") is not None:
                break
            import time

            time.sleep(0.01)
        first = system.latest("cf1")
        assert first.pos == pytest.approx([1.0, 2.0, 3.0])
        assert first.quat == pytest.approx([np.sqrt(0.5), np.sqrt(0.5), 0.0, 0.0], abs=1e-6)
        assert system.latest("cf2").pos == pytest.approx([-1.0, 0.0, 0.5])
        assert system.latest("cf3") is None
    finally:
        system.close()


def test_an_unknown_motion_capture_system_is_one_clear_error():
    pytest.importorskip("motioncapture")
    with pytest.raises(ConfigError, match="--mocap: nosuch could not be reached"):
        MotionCaptureSystem("nosuch", {})


def test_tetherlift_fly_forwards_a_motion_capture_system_to_vehicles_that_need_it(tmp_path):
    """The command line end to end: vehicles that have no position without external vision,
    libmotioncapture's mock system standing their rigid bodies where they start."""
    import json
    import subprocess
    import sys

    from .conftest import free_ports, sitl_process

    pytest.importorskip("motioncapture")
    starts = load_scenario("paper-sim-4uav").uavs
    bodies = ";".join(f"uav{i + 1}({x},{y},{z},1,0,0,0)" for i, (x, y, z) in enumerate(starts))
    base = free_ports(4)
    with sitl_process(base, 600.0, "--vision-timeout", "0.5"):
        fly = [sys.executable, "-m", "tetherlift", "fly", "paper-sim-4uav"]
        fly += ["--base-port", str(base), "--duration", "1", "--out", str(tmp_path)]
        fly += ["--mocap", "mock", "--mocap-option", f"rigid_bodies={bodies}"]
        done = subprocess.run(fly, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    events = [e.split(": ", 1)[1] for e in metrics["events"]]
    assert "flying" in events and events[-1] == "done: every vehicle landing"
    assert min(metrics["mocap_poses_forwarded"]) > 50  # the mock's 100 Hz, over seconds

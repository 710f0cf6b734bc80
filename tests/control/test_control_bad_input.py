"""Bad input to the flight stack and the loop: one clear message, nothing computed lost."""

import dataclasses

import numpy as np
import pytest

from tests.conftest import PAPER_UAVS, paper_simulator
from tetherlift import ConfigError, SimulationDiverged
from tetherlift.control import ControlGains, FlightStack, hold_reference
from tetherlift.loop import ClosedLoop
from tetherlift.loop.sensing import Sensor
from tetherlift.plan.scripted import FormationTranslation
from tetherlift.sim import UavTeam
from tetherlift.sim.sensors import MotionCapture


@pytest.mark.parametrize(
    ("build", "field"),
    [
        (lambda: ControlGains(position_c=(2.0, float("nan"), 2.0)), "controller.position_c[1]"),
        (lambda: ControlGains(max_tilt_rad=2.0), "controller.max_tilt_rad"),
        (lambda: ControlGains(attitude_acc_filter_s=0.0), "controller.attitude_acc_filter_s"),
        (lambda: MotionCapture(position_noise_m=-1.0), "sensors.position_noise_m"),
        (lambda: MotionCapture(delay_steps=1.5), "sensors.delay_steps"),
        (lambda: FormationTranslation(distance_m=1.0, speed_m_s=2.0), "reference.distance_m"),
        (lambda: FormationTranslation(direction=(0, 0, 0)), "reference.direction"),
    ],
)
def test_invalid_settings_name_the_field(build, field):
    with pytest.raises(ConfigError, match=field.replace("[", r"\[").replace("]", r"\]")):
        build()


def test_a_nan_observation_is_reported_not_flown():
    sim = paper_simulator()
    obs = Sensor(sim).observe()
    pos = obs.uav_pos.copy()
    pos[2, 1] = np.nan
    bad = dataclasses.replace(obs, uav_pos=pos)
    with pytest.raises(ConfigError, match="not finite"):
        FlightStack(sim.team).update(bad, hold_reference(PAPER_UAVS))


def test_divergence_keeps_the_log_so_far():
    """A disturbance too large for any team: the state overflows, the error names the step,
    and the log up to it survives."""
    sim = paper_simulator()
    loop = ClosedLoop(sim, disturbance_force=np.full((4, 3), 1e20))
    with pytest.raises(SimulationDiverged) as err:
        loop.run(5.0, log_every=1)
    assert f"step {err.value.step}" in str(err.value)
    log = err.value.partial_log
    assert log.time.size > 0
    assert log.time[-1] <= err.value.time_s
    assert np.all(np.isfinite(log.uav_pos))


def test_observer_gains_too_fast_for_the_step_are_refused():
    # critically damped, both poles at -2500 1/s: fine in continuous time
    fast = ControlGains(observer_l1_per_s=5000.0, observer_l2_per_s2=6.25e6)
    with pytest.raises(ConfigError, match="too fast for the control step"):
        FlightStack(UavTeam.build(4), fast, dt=1e-3)
    FlightStack(UavTeam.build(4), fast, dt=1e-4)

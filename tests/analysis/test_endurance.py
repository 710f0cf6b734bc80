"""Endurance: the rotors' power by momentum theory, the energy a flight used, the time left."""

import numpy as np
import pytest

from tetherlift.analysis.endurance import (
    AIR_DENSITY_KG_M3,
    BATTERY_RESERVE,
    BATTERY_WH_PER_KG,
    DISC_LOADING_N_M2,
    airframe_energy,
    endurance_metrics,
    rotor_power_w,
)
from tetherlift.runlog import RunLog, make_log
from tetherlift.scenarios.config import load_scenario
from tetherlift.vehicles import GRAVITY_M_S2


def test_rotor_power_is_thrust_times_the_induced_velocity_over_the_figure_of_merit():
    thrust, area, merit = np.array([10.0, 39.24, 250.0]), np.array([0.1, 0.45, 3.0]), 0.7
    induced = np.sqrt(thrust / (2.0 * AIR_DENSITY_KG_M3 * area))  # m/s, the disc's v_i
    np.testing.assert_allclose(rotor_power_w(thrust, area, merit), thrust * induced / merit)
    assert rotor_power_w(-5.0, 0.45, 0.7) == 0.0  # no thrust, no power


def held_log(scenario, thrust_n: np.ndarray, seconds: float) -> RunLog:
    """A log of the scenario's team holding ``thrust_n`` (n,) N for ``seconds``."""
    n, m = len(scenario.uavs), len(scenario.obstacles)
    arrays = make_log(101, n, m)
    arrays.count[0] = 101
    arrays.time[:] = np.linspace(0.0, seconds, 101)
    arrays.thrust[:] = thrust_n
    return RunLog.from_arrays(arrays)


def test_a_held_thrust_uses_power_times_time_and_leaves_the_rest_of_the_battery():
    scenario = load_scenario("paper-sim-4uav")  # four 4 kg UAVs, defaults from the mass
    area, battery, merit = airframe_energy(scenario)
    np.testing.assert_allclose(area, 4.0 * GRAVITY_M_S2 / DISC_LOADING_N_M2)
    np.testing.assert_allclose(battery, BATTERY_WH_PER_KG * 4.0)
    thrust = np.array([50.0, 55.0, 60.0, 45.0])
    figures = endurance_metrics(held_log(scenario, thrust, 60.0), scenario)
    power = thrust**1.5 / (merit * np.sqrt(2.0 * AIR_DENSITY_KG_M3 * area))
    np.testing.assert_allclose(figures["mean_power_w"], power)
    np.testing.assert_allclose(figures["energy_used_wh"], power * 60.0 / 3600.0)
    left_s = (battery * (1.0 - BATTERY_RESERVE) * 3600.0 - power * 60.0) / power
    np.testing.assert_allclose(figures["endurance_s"], left_s)
    assert figures["team_endurance_s"] == pytest.approx(left_s[2])  # the most loaded UAV


def test_an_airframe_given_battery_and_discs_are_used_and_a_longer_flight_has_less_left():
    scenario = load_scenario("paper-sim-4uav")
    airframe = scenario.uav.model_copy(update={"battery_wh": 300.0, "rotor_disc_area_m2": 1.0})
    given = scenario.model_copy(update={"uav": airframe})
    area, battery, _ = airframe_energy(given)
    assert np.all(area == 1.0) and np.all(battery == 300.0)
    thrust = np.full(4, 50.0)
    short = endurance_metrics(held_log(given, thrust, 30.0), given)["team_endurance_s"]
    long = endurance_metrics(held_log(given, thrust, 90.0), given)["team_endurance_s"]
    assert long == pytest.approx(short - 60.0)  # the same power: a minute less left

"""Telling the air from the cables: on data that meets the separation's assumptions it gives
the cables' tensions back exactly, and in a steady crosswind the planner balances the true
tensions with it (and does not without it)."""

import numpy as np
import pytest

from tetherlift.analysis.metrics import compute_metrics
from tetherlift.contracts import AirSignals, make_estimate_arrays
from tetherlift.control.reference import hold_reference
from tetherlift.estimation.air_separation import AirSeparation, separate_air
from tetherlift.measures import tension_spread
from tetherlift.scenarios.config import load_scenario, validate_scenario
from tetherlift.scenarios.mission import fly
from tetherlift.vehicles import GRAVITY_M_S2, UavTeam


def _tensions_holding(rng, n, payload_kg, acc):
    """n cable tensions (payload towards UAV, N) that hold a payload of ``payload_kg``
    accelerating at ``acc`` (3,) m/s^2: their sum is ``m (acc + g e3)``."""
    raw = rng.uniform(-1.0, 1.0, (n, 3)) + (0.0, 0.0, 2.0)
    return raw - raw.mean(axis=0) + payload_kg * (acc + (0.0, 0.0, GRAVITY_M_S2)) / n


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_common_push_shared_by_mass_is_taken_out_exactly(seed):
    rng = np.random.default_rng(seed)
    n = 6
    team = UavTeam.build(n, mass=rng.uniform(1.0, 3.0, n))
    acc = np.array([*rng.uniform(-1.0, 1.0, 2), rng.uniform(-0.5, 0.5)])
    tension = _tensions_holding(rng, n, rng.uniform(0.5, 5.0), acc)
    push = np.array([*rng.uniform(-3.0, 3.0, 2), 0.0])  # N, the air on the whole team
    drag = team.mass[:, None] / team.mass.sum() * push
    est, cable = make_estimate_arrays(n), make_estimate_arrays(n)
    est.tension[:] = tension - drag  # what each observer reads: the cable, less the air
    est.tension_rate[:] = rng.normal(size=(n, 3))
    ref = hold_reference(np.zeros((n, 3)))
    ref.acc[:] = acc
    params, state = AirSeparation().build(team, 1e-3)
    separate_air(params, state, AirSignals(ref, est, cable))
    assert np.allclose(cable.tension, tension, rtol=0.0, atol=1e-12)
    assert np.array_equal(cable.tension_rate, est.tension_rate)
    # a UAV out of the team keeps what its observer reads and takes no share of the air
    state.member[2] = False
    state.started[0] = False
    keep = np.delete(np.arange(n), 2)
    tension[keep] = _tensions_holding(rng, n - 1, 2.0, acc)
    drag = np.zeros((n, 3))
    drag[keep] = team.mass[keep, None] / team.mass[keep].sum() * push
    est.tension[:] = tension - drag
    separate_air(params, state, AirSignals(ref, est, cable))
    assert np.allclose(cable.tension, tension, rtol=0.0, atol=1e-12)
    assert np.array_equal(cable.tension[2], est.tension[2])


def test_the_airs_estimate_is_low_passed_over_its_filter_time():
    team = UavTeam.build(3, mass=2.0)
    est, cable = make_estimate_arrays(3), make_estimate_arrays(3)
    est.tension[:] = (0.0, 0.0, 5.0)
    ref = hold_reference(np.zeros((3, 3)))
    dt, filter_s = 1e-3, 0.5
    params, state = AirSeparation(filter_s=filter_s).build(team, dt)
    separate_air(params, state, AirSignals(ref, est, cable))  # starts from still air
    est.tension[:, 0] -= 1.0  # a step of 3 N of air along x on the team
    for _ in range(round(filter_s / dt)):
        separate_air(params, state, AirSignals(ref, est, cable))
    assert state.air_force[0] == pytest.approx(3.0 * (1.0 - np.exp(-1.0)), rel=1e-3)


def _crosswind_flight(separate: bool) -> dict:
    data = load_scenario("paper-sim-4uav").model_dump(mode="json")
    data.update(
        name="crosswind",
        obstacles=[],
        wind={"mean_m_s": [0.0, 5.0, 0.0], "gust_time_s": 0.0},
        estimation={"air_separation": separate},
    )
    scenario = validate_scenario(data)
    flight = fly(scenario)
    assert flight.diverged is None
    metrics = compute_metrics(flight.log, scenario, flight.wall_time_s)
    t = flight.log.time
    late = t > t[-1] - 5.0
    metrics["spread_late"] = float(
        tension_spread(np.linalg.norm(flight.log.tension[late], axis=2)).mean()
    )
    return metrics


def test_in_a_steady_crosswind_the_planner_balances_the_true_tensions():
    separated = _crosswind_flight(True)
    weight = separated["payload_weight_N"]
    assert separated["reached_target"]
    assert separated["estimator_rms_N"] <= 0.05 * weight
    assert separated["spread_late"] <= 0.05
    # the same flight reading drag as tension: the estimate is off by the drag, and the
    # planner balances tension plus drag
    unseparated = _crosswind_flight(False)
    assert unseparated["estimator_rms_N"] > 2.0 * separated["estimator_rms_N"]
    assert unseparated["spread_late"] > 2.0 * separated["spread_late"]

"""How long each UAV's battery lasts, from the thrust it flew with.

Each rotor system is taken as an actuator disc (momentum theory): producing thrust T (N)
through a total disc area A (m^2) in air of density rho takes the ideal induced power
T v_i with v_i = sqrt(T / (2 rho A)), the induced velocity, and the rotors need that over
their figure of merit FM (0.6-0.8 for multirotor propellers):

    P = T^(3/2) / (FM sqrt(2 rho A))    W

This is the hover power at the thrust flown: forward flight at a few m/s takes somewhat
less induced power, climbing more, and the avionics' few watts are left out, so the figures
are a hover estimate, the same rule for every planner compared.

Per UAV, from the commanded thrust of the log (clipped to the airframe's limits):
``energy_used_wh`` is the power integrated over the flight; ``endurance_s`` the flight time
left after it, the usable energy that remains (the battery less ``BATTERY_RESERVE``) at the
mean power of the flight; ``team_endurance_s`` is the shortest: a team is as long-lived as
its most loaded UAV, which is why the paper balances the tensions (its Cases I and II).

Airframe defaults (``uav:`` in a scenario, per UAV when a team is mixed), from the mass:
``rotor_disc_area_m2`` gives a disc loading of ``DISC_LOADING_N_M2`` at hover (a 4 kg
quadrotor with 15-inch propellers has about 87 N/m^2, a Crazyflie about 50);
``battery_wh`` is ``BATTERY_WH_PER_KG`` per kilogram of the UAV (a 4 kg UAV: 160 Wh, a
6S 6 Ah pack is 133 Wh); ``figure_of_merit`` defaults to 0.7.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import trapezoid

from tetherlift.runlog import RunLog
from tetherlift.scenarios.config import Scenario
from tetherlift.vehicles import GRAVITY_M_S2

AIR_DENSITY_KG_M3 = 1.225  # sea level, 15 C
DISC_LOADING_N_M2 = 80.0  # the default disc area's hover loading
BATTERY_WH_PER_KG = 40.0  # the default battery's energy per kilogram of UAV
BATTERY_RESERVE = 0.2  # of the battery kept, not flown


def rotor_power_w(thrust_n, disc_area_m2, figure_of_merit, air_density=AIR_DENSITY_KG_M3):
    """Power (W) to produce ``thrust_n`` (N, >= 0; arrays broadcast) through
    ``disc_area_m2`` with this figure of merit (momentum theory, see the module)."""
    thrust = np.maximum(np.asarray(thrust_n, dtype=float), 0.0)
    return thrust**1.5 / (figure_of_merit * np.sqrt(2.0 * air_density * disc_area_m2))


def airframe_energy(scenario: Scenario) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each UAV's rotor disc area (n,) m^2, battery (n,) Wh and figure of merit (n,), its
    airframe's or the defaults from its mass."""
    mass = scenario.airframe_array("mass")
    area, battery, merit = (
        np.array([getattr(a, name) or np.nan for a in scenario.airframes], dtype=float)
        for name in ("rotor_disc_area_m2", "battery_wh", "figure_of_merit")
    )
    area = np.where(np.isnan(area), mass * GRAVITY_M_S2 / DISC_LOADING_N_M2, area)
    battery = np.where(np.isnan(battery), BATTERY_WH_PER_KG * mass, battery)
    return area, battery, merit


def power_w(log: RunLog, scenario: Scenario) -> np.ndarray:
    """(K, n) W, each UAV's rotor power at each logged sample."""
    area, _, merit = airframe_energy(scenario)
    thrust = np.minimum(log.thrust, scenario.team().thrust_max)
    return rotor_power_w(thrust, area, merit)


def endurance_metrics(log: RunLog, scenario: Scenario) -> dict:
    """``energy_used_wh``, ``mean_power_w`` and ``endurance_s`` (one per UAV) and
    ``team_endurance_s`` (the module says how)."""
    power = power_w(log, scenario)
    _, battery, _ = airframe_energy(scenario)
    if len(log.time) > 1:
        used_j = trapezoid(power, log.time, axis=0)
        mean_w = used_j / (log.time[-1] - log.time[0])
    else:
        used_j, mean_w = np.zeros(power.shape[1]), power[0]
    left_j = np.maximum(battery * (1.0 - BATTERY_RESERVE) * 3600.0 - used_j, 0.0)
    endurance = np.where(mean_w > 0.0, left_j / np.maximum(mean_w, 1e-12), np.inf)
    finite = endurance[np.isfinite(endurance)]
    return {
        "energy_used_wh": [float(e) for e in used_j / 3600.0],
        "mean_power_w": [float(p) for p in mean_w],
        "endurance_s": [float(e) if np.isfinite(e) else None for e in endurance],
        "team_endurance_s": float(finite.min()) if finite.size else None,
    }

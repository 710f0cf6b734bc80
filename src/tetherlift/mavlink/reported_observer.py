"""The tension observer (15) on what position-controlled vehicles report, for
``tetherlift fly --setpoints position``.

A vehicle that keeps its own position loop chooses its own thrust: the team's controller
does not fly it, so the observer cannot take a controller's command as the known force.
It takes what each vehicle says its loops ask for instead, ATTITUDE_TARGET's normalised
thrust in newtons by the vehicle's thrust map, along the body's z axis of its reported
attitude, less its weight (``f R e3 - m g e3``, world ENU, N), with the velocity it reports.
What that force does not explain is the cable's pull (and the air's), as in the simulated
loop. It reads nothing but the vehicles' telemetry and the team's own airframes.
"""

from __future__ import annotations

import numpy as np

from tetherlift.contracts import EstimateArrays, ObservationArrays, make_estimate_arrays
from tetherlift.control.gains import ControlGains
from tetherlift.control.observer import estimate_tension, propagate_observer, start_observer
from tetherlift.jit import warm_up
from tetherlift.rotations import thrust_direction_from_euler
from tetherlift.vehicles import GRAVITY_M_S2, UavTeam


class ReportedForceObserver:
    """Every vehicle's tension estimate from its reported thrust, attitude and velocity.

    Parameters
    ----------
    team : the vehicles' airframes (their masses, kg).
    dt : s between two :meth:`step` calls (the setpoint period).
    gains : its gains L1 and L2 (``observer_l1_per_s``, ``observer_l2_per_s2``), as a team
        flies them (:meth:`ControlGains.for_team`).
    obs : the observation the vehicles' telemetry is written into before each step.
    """

    def __init__(self, team: UavTeam, dt: float, gains: ControlGains, obs: ObservationArrays):
        l1 = np.array(gains.observer_l1_per_s, dtype=float)
        l2 = np.array(gains.observer_l2_per_s2, dtype=float)
        self.mass = np.asarray(team.mass, dtype=float)
        self.obs = obs
        n = team.n
        self.est: EstimateArrays = make_estimate_arrays(n)
        xi1, xi2 = np.zeros((n, 3)), np.zeros((n, 3))
        self.known_force = np.zeros((n, 3))
        est, vel = self.est, obs.uav_vel
        self._calls = (  # the observer's kernels and their arguments, in the order of a step
            (start_observer, (l1, l2, self.mass, vel, xi1, xi2)),
            (estimate_tension, (l1, l2, self.mass, vel, xi1, xi2, est.tension, est.tension_rate)),
            (
                propagate_observer,
                (l1, l2, float(dt), self.known_force, est.tension, est.tension_rate, xi1, xi2),
            ),
        )
        self.started = False

    def warm_up(self) -> None:
        """Compile (or load) the observer's kernels for its buffers, before a flight."""
        for function, args in self._calls:
            warm_up(function, *args)
        warm_up(thrust_direction_from_euler, 0.0, 0.0, 0.0)

    def step(self, thrust_n: np.ndarray) -> EstimateArrays:
        """This step's estimates (the first call starts them at 0 from the velocities), then
        the observer advanced under the vehicles' reported thrusts ``thrust_n`` (n,) N."""
        (start, start_args), (estimate, estimate_args), (propagate, propagate_args) = self._calls
        if not self.started:
            start(*start_args)
            self.started = True
        estimate(*estimate_args)
        for i in range(self.mass.shape[0]):
            direction = thrust_direction_from_euler(*self.obs.euler[i])
            self.known_force[i] = float(thrust_n[i]) * np.array(direction)
            self.known_force[i, 2] -= self.mass[i] * GRAVITY_M_S2
        propagate(*propagate_args)
        return self.est

"""The team's sensing outside the compiled loop: the sensors and the team's state estimator
on a simulator, for Python-level loops (tests, notebooks, a hand-written control loop).

The loop layer joins the truth side (:mod:`tetherlift.sim.sensors`, which measures) and the
team's side (:mod:`tetherlift.estimation.state_estimator`, which estimates); neither imports
the other.
"""

from __future__ import annotations

from tetherlift.contracts import (
    EstimatorSignals,
    SensorSignals,
    make_observation_arrays,
    make_sensor_readings,
)
from tetherlift.estimation.state_estimator import StateEstimator, estimate_states
from tetherlift.observation import Observation
from tetherlift.sim.sensors import MotionCapture, observe
from tetherlift.validation import as_array


class Sensor:
    """Sensors attached to a simulator, for Python-level loops.

    ``observe()`` measures the simulator's current state and returns an
    :class:`~tetherlift.observation.Observation` whose command fields are the last ones given
    to :meth:`record_commands`: for :class:`~tetherlift.sim.sensors.MotionCapture` the
    measurement itself, for :class:`~tetherlift.sim.sensors.LabSensors` the team's state
    estimate from the readings (``estimator``, default the one matched to the sensors,
    :meth:`StateEstimator.for_sensors
    <tetherlift.estimation.state_estimator.StateEstimator.for_sensors>`); the raw readings of
    the step are in :attr:`readings`.
    """

    def __init__(self, sim, config=None, target=(0.0, 0.0, 0.0), estimator=None):
        config = MotionCapture() if config is None else config
        self.sim = sim
        self.params, self.state = config.build(sim.n, sim.dt)
        self.readings = make_sensor_readings(sim.n)
        self.obs = make_observation_arrays(sim.n, len(sim.obstacles))
        self.obs.target[:] = as_array("target", target, (3,))
        if estimator is None:
            estimator = StateEstimator.for_sensors(config)
        self.estimator = estimator.build(sim.n, sim.dt)

    def record_commands(self, thrust, torque) -> None:
        """Remember the team's own commands, reported in the next observations."""
        self.obs.thrust_cmd[:] = thrust
        self.obs.torque_cmd[:] = torque

    def observe(self) -> Observation:
        """Measure (and estimate) now."""
        model, st = self.sim.arrays
        observe(self.params, self.state, SensorSignals(model, st, self.readings, self.obs))
        estimate_states(
            self.estimator.params, self.estimator.state, EstimatorSignals(self.readings, self.obs)
        )
        return Observation.snapshot(self.obs)

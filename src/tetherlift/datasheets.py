"""Typical figures of a lab team's sensors: the defaults of the simulated lab sensors
(:class:`~tetherlift.sim.sensors.LabSensors`, ``sensors: {kind: lab}``) and of the state
estimator that trusts them (:class:`~tetherlift.estimation.StateEstimator`), kept in one
place so the two sides start from the same datasheet.

An optical motion-capture system (sub-millimetre noise, 200 Hz, 5 ms from exposure to the
team) and a MEMS IMU with the noise densities and bias random walks of the EuRoC data set's
ADIS16448 (continuous-time densities; SI units).
"""

MOCAP_RATE_HZ = 200.0
MOCAP_LATENCY_S = 0.005
MOCAP_POSITION_NOISE_M = 0.0005
MOCAP_ATTITUDE_NOISE_RAD = 0.002
GYRO_NOISE_DENSITY = 1.7e-4  # rad/s/sqrt(Hz)
GYRO_BIAS_WALK = 1.9e-5  # rad/s^2/sqrt(Hz)
ACCEL_NOISE_DENSITY = 2.0e-3  # m/s^2/sqrt(Hz)
ACCEL_BIAS_WALK = 3.0e-3  # m/s^3/sqrt(Hz)
GYRO_BIAS_RAD_S = 0.005  # the starting bias's standard deviation, per axis
ACCEL_BIAS_M_S2 = 0.05

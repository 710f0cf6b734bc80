"""The team's state estimation: each UAV's position, velocity and attitude from its own
motion-capture frames and IMU (:mod:`tetherlift.estimation.state_estimator`)."""

from tetherlift.estimation.state_estimator import StateEstimator

__all__ = ["StateEstimator"]

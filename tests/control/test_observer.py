"""The observer's error follows the linear error dynamics derived for it (Appendix A).

Prediction: ``e1' = -L1 e1 + e2``, ``e2' = T'' - L2 e1`` is the same as ``T^`` being the
output of ``x' = [[-L1, 1], [-L2, 0]] x + (L1, L2) T`` driven by the true tension. The test
drives that linear system with the simulator's true tensions only (not with anything the
observer computed) and compares its output with the observer's estimate in closed loop.
"""

import numpy as np
import pytest
from scipy.linalg import expm

from tests.conftest import paper_simulator
from tetherlift.control import ControlGains
from tetherlift.estimation.air_separation import AirSeparation
from tetherlift.loop import ClosedLoop


def predicted_estimate(tension: np.ndarray, dt: float, l1: float, l2: float, exact: bool):
    """T^ at the start of each step from the true step-mean tensions (k, n, 3), zero start.

    ``exact``: exact zero-order-hold discretisation of the continuous error dynamics;
    otherwise the forward-Euler discretisation the 1 kHz observer implements.
    """
    A = np.array([[-l1, 1.0], [-l2, 0.0]])
    B = np.array([l1, l2])
    if exact:
        M = expm(np.block([[A, B[:, None]], [np.zeros((1, 3))]]) * dt)
        Ad, Bd = M[:2, :2], M[:2, 2]
    else:
        Ad, Bd = np.eye(2) + dt * A, dt * B
    x = np.zeros((2,) + tension.shape[1:])
    out = np.empty_like(tension)
    for k in range(tension.shape[0]):
        out[k] = x[0]
        x = np.tensordot(Ad, x, axes=1) + Bd[:, None, None] * tension[k]
    return out


@pytest.mark.parametrize("cable_model", ["inextensible", "elastic"])
def test_estimation_error_matches_the_linear_prediction(cable_model):
    sim = paper_simulator(cable_model)
    # the observer's own estimate, logged as it is (no air to separate from the cables)
    log = ClosedLoop(sim, air_separation=AirSeparation(enabled=False)).run(4.0, log_every=1)
    # The force each cable applied over each step: the mean tension plus any slack-to-taut
    # impulse, along the cable.
    along = log.uav_pos - log.payload_pos[:, None, :]
    along /= np.linalg.norm(along, axis=2, keepdims=True)
    force = log.tension + (log.impulse / sim.dt)[:, :, None] * along
    weight = 6.0 * 9.81
    # The estimation error is large (zero start, then the payload swings) ...
    assert np.max(np.abs(log.tension - log.tension_est)) > 0.1 * weight
    # ... and the observer follows the prediction to a small fraction of the payload weight:
    # exactly its own discretisation, and the continuous dynamics up to O(dt) terms.
    for exact, tol in ((False, 1e-3), (True, 3e-3)):
        gains = ControlGains()
        l1, l2 = gains.observer_l1_per_s[0], gains.observer_l2_per_s2[0]
        pred = predicted_estimate(force, sim.dt, l1, l2, exact)
        assert np.max(np.abs(log.tension_est - pred)) < tol * weight

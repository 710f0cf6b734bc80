"""What the flight stack is asked to track: each UAV's desired position and its derivatives.

The planner (or any other source) writes a :class:`ReferenceArrays` every control step. The
derivatives up to jerk are needed because the position law feeds the desired attitude rates
forward analytically (see :mod:`tetherlift.control.position`).
"""

import numpy as np

from tetherlift.contracts import ReferenceArrays


def hold_reference(positions, yaw=0.0) -> ReferenceArrays:
    """Hold every UAV at ``positions`` (n, 3) m with heading ``yaw`` rad."""
    pos = np.array(positions, dtype=float).reshape(-1, 3)
    n = pos.shape[0]
    zero = np.zeros((n, 3))
    return ReferenceArrays(pos, zero.copy(), zero.copy(), zero.copy(), np.full(n, float(yaw)))

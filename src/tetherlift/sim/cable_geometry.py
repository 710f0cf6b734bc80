"""Geometry of the cables: directions, spans and span rates, and whether a cable can move."""

import math

from tetherlift.jit import kernel


@kernel
def cable_geometry(pos, vel, ppos, pvel, q, r, rdot):
    """Unit vectors q (n, 3) payload -> UAV, distances r (n,) m, and rates r' (n,) m/s."""
    n = pos.shape[0]
    for i in range(n):
        d0 = pos[i, 0] - ppos[0]
        d1 = pos[i, 1] - ppos[1]
        d2 = pos[i, 2] - ppos[2]
        ri = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if ri < 1e-12:
            q[i, 0], q[i, 1], q[i, 2] = 0.0, 0.0, 1.0
            ri = 0.0
        else:
            q[i, 0], q[i, 1], q[i, 2] = d0 / ri, d1 / ri, d2 / ri
        r[i] = ri
        rdot[i] = (
            q[i, 0] * (vel[i, 0] - pvel[0])
            + q[i, 1] * (vel[i, 1] - pvel[1])
            + q[i, 2] * (vel[i, 2] - pvel[2])
        )


@kernel
def is_movable(q, i, comp_i, WL):
    """Whether cable i can move at all: its Delassus diagonal comp_i + q_i . W_L q_i > 0."""
    qwq = 0.0
    for a in range(3):
        for c in range(3):
            qwq += q[i, a] * WL[a, c] * q[i, c]
    return comp_i + qwq > 1e-15

"""The tension observer (15), corrected as in Appendix A, for every UAV at once.

For UAV i with mass m, velocity v and the known force ``f_u = u_F R e3 + m g`` (thrust plus
weight; ``g = (0, 0, -9.81)`` m/s^2), the cable pulls the UAV with ``-T`` so ``m v' = f_u - T``.
The observer is

    T^  = xi1 - m L1 v,     xi1' = L1 (f_u - T^) + Td^
    Td^ = xi2 - m L2 v,     xi2' = L2 (f_u - T^)

which uses no acceleration measurement: the velocity enters only through ``m L v``. Its errors
``e1 = T - T^``, ``e2 = T' - Td^`` obey the linear dynamics ``e1' = -L1 e1 + e2`` and
``e2' = T'' - L2 e1`` (equivalently ``T^ = (L1 s + L2) / (s^2 + L1 s + L2) T``). L1 (1/s)
and L2 (1/s^2) are per-axis; see :mod:`tetherlift.control.gains`. In discrete time the
auxiliary states are advanced by forward Euler over the control step, with the command that
will be applied during it.
"""

from tetherlift.jit import kernel


@kernel
def estimate_tension(l1, l2, mass, vel, xi1, xi2, tension_est, tension_rate_est):
    """Write ``T^`` (n, 3) N and ``Td^`` (n, 3) N/s from the auxiliary states and ``vel``
    (n, 3) m/s."""
    for i in range(vel.shape[0]):
        for c in range(3):
            tension_est[i, c] = xi1[i, c] - mass[i] * l1[c] * vel[i, c]
            tension_rate_est[i, c] = xi2[i, c] - mass[i] * l2[c] * vel[i, c]


@kernel
def start_observer(l1, l2, mass, vel, xi1, xi2):
    """Set the auxiliary states so that the first estimates are ``T^ = Td^ = 0``."""
    for i in range(vel.shape[0]):
        for c in range(3):
            xi1[i, c] = mass[i] * l1[c] * vel[i, c]
            xi2[i, c] = mass[i] * l2[c] * vel[i, c]


@kernel
def propagate_observer(l1, l2, dt, known_force, tension_est, tension_rate_est, xi1, xi2):
    """Advance the auxiliary states over one step of ``dt`` s under ``known_force`` (n, 3) N."""
    for i in range(known_force.shape[0]):
        for c in range(3):
            innovation = known_force[i, c] - tension_est[i, c]
            xi1[i, c] += dt * (l1[c] * innovation + tension_rate_est[i, c])
            xi2[i, c] += dt * l2[c] * innovation

"""A rigid payload's attitude: its world-frame inverse inertia, and its quaternion kept
unit and turned by a projection's correction."""

import math

from tetherlift.jit import kernel
from tetherlift.rotations import rotate_quat, rotation_from_quat


@kernel
def world_inverse_inertia(inv, rotation, WL):
    """Write a rigid payload's world-frame inverse inertia ``R I^-1 R^T`` into the lower
    right 3 x 3 block of ``WL`` (6, 6), from its body-frame one ``inv`` (3, 3) and its
    rotation ``rotation`` (3, 3, body to world)."""
    for a in range(3):
        for c in range(3):
            acc = 0.0
            for e in range(3):
                for f in range(3):
                    acc += rotation[a, e] * inv[e, f] * rotation[c, f]
            WL[3 + a, 3 + c] = acc


@kernel
def set_payload_attitude(quat, rotation):
    """Renormalise a rigid payload's quaternion ``quat`` (4,) and write its ``rotation``
    (3, 3)."""
    norm = math.sqrt(quat[0] ** 2 + quat[1] ** 2 + quat[2] ** 2 + quat[3] ** 2)
    for a in range(4):
        quat[a] /= norm
    rotation_from_quat(quat[0], quat[1], quat[2], quat[3], rotation)


@kernel
def turn_payload(quat, R, dx, dy, dz):
    """Turn a rigid payload of quaternion ``quat`` (4,) and rotation ``R`` (3, 3) by the
    world-frame rotation vector (dx, dy, dz) rad (a projection's correction), both
    updated."""
    bx = R[0, 0] * dx + R[1, 0] * dy + R[2, 0] * dz
    by = R[0, 1] * dx + R[1, 1] * dy + R[2, 1] * dz
    bz = R[0, 2] * dx + R[1, 2] * dy + R[2, 2] * dz
    row = quat.reshape((1, 4))
    rotate_quat(row, 0, bx, by, bz)
    rotation_from_quat(quat[0], quat[1], quat[2], quat[3], R)

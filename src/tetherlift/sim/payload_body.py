"""A rigid payload on its own: its motion without the cables (floor contact at its
corners, angular drag, the gyroscopic term), its contact at a step's start, its world-frame
inverse inertia, and its quaternion kept unit and turned by a projection's correction. The
cables' part is :mod:`tetherlift.sim.translation`'s."""

import math

from tetherlift.jit import kernel
from tetherlift.rotations import rotate_quat, rotation_from_quat
from tetherlift.sim.cable_geometry import cable_anchors
from tetherlift.sim.state import (
    CONTACT_FREE,
    CONTACT_SLIDING,
    CONTACT_STICKING,
    CONTACT_TOL_M,
    STICK_SPEED,
)

FRICTION_SPEED = 0.01  # m/s: a rigid payload's corner friction is regularised below this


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


@kernel
def rigid_body_free(model, ppos, pvel, quat, omega_body, payload_force, ws):
    """A rigid payload at an RK4 stage: its rotation ``ws.srot``, the inverse inertia in
    ``ws.WL``, and its acceleration without cable tension ``ws.afree`` (world frame: linear
    m/s^2, then angular rad/s^2) under ``payload_force`` (3,) N, the floor's corner contacts,
    the angular drag and the gyroscopic term."""
    R = ws.srot
    norm = math.sqrt(quat[0] ** 2 + quat[1] ** 2 + quat[2] ** 2 + quat[3] ** 2)
    rotation_from_quat(quat[0] / norm, quat[1] / norm, quat[2] / norm, quat[3] / norm, R)
    world_inverse_inertia(model.payload_inv_inertia, R, ws.WL)
    w0, w1, w2 = omega_body[0], omega_body[1], omega_body[2]
    ww0 = R[0, 0] * w0 + R[0, 1] * w1 + R[0, 2] * w2
    ww1 = R[1, 0] * w0 + R[1, 1] * w1 + R[1, 2] * w2
    ww2 = R[2, 0] * w0 + R[2, 1] * w1 + R[2, 2] * w2
    f0, f1, f2 = payload_force[0], payload_force[1], payload_force[2]
    t0 = t1 = t2 = 0.0  # world-frame torque about the centre of mass
    if model.ground_enabled:
        zg = model.ground_height
        mu = model.ground_friction
        corners = model.payload_corners
        for c in range(corners.shape[0]):
            r0 = R[0, 0] * corners[c, 0] + R[0, 1] * corners[c, 1] + R[0, 2] * corners[c, 2]
            r1 = R[1, 0] * corners[c, 0] + R[1, 1] * corners[c, 1] + R[1, 2] * corners[c, 2]
            r2 = R[2, 0] * corners[c, 0] + R[2, 1] * corners[c, 1] + R[2, 2] * corners[c, 2]
            depth = zg - (ppos[2] + r2)
            if depth <= 0.0:
                continue
            v0 = pvel[0] + ww1 * r2 - ww2 * r1
            v1 = pvel[1] + ww2 * r0 - ww0 * r2
            v2 = pvel[2] + ww0 * r1 - ww1 * r0
            normal = max(0.0, model.contact_stiffness * depth - model.contact_damping * v2)
            slip = math.sqrt(v0 * v0 + v1 * v1 + FRICTION_SPEED * FRICTION_SPEED)
            c0 = -mu * normal * v0 / slip
            c1 = -mu * normal * v1 / slip
            f0 += c0
            f1 += c1
            f2 += normal
            t0 += r1 * normal - r2 * c1
            t1 += r2 * c0 - r0 * normal
            t2 += r0 * c1 - r1 * c0
    inv_m = 1.0 / model.payload_mass
    ws.afree[0] = f0 * inv_m
    ws.afree[1] = f1 * inv_m
    ws.afree[2] = f2 * inv_m
    # body frame: tau_b = R^T tau - drag omega - omega x I omega; alpha = R I^-1 tau_b
    inertia = model.payload_inertia
    h0 = inertia[0, 0] * w0 + inertia[0, 1] * w1 + inertia[0, 2] * w2
    h1 = inertia[1, 0] * w0 + inertia[1, 1] * w1 + inertia[1, 2] * w2
    h2 = inertia[2, 0] * w0 + inertia[2, 1] * w1 + inertia[2, 2] * w2
    drag = model.payload_angular_drag
    b0 = R[0, 0] * t0 + R[1, 0] * t1 + R[2, 0] * t2 - drag * w0 - (w1 * h2 - w2 * h1)
    b1 = R[0, 1] * t0 + R[1, 1] * t1 + R[2, 1] * t2 - drag * w1 - (w2 * h0 - w0 * h2)
    b2 = R[0, 2] * t0 + R[1, 2] * t1 + R[2, 2] * t2 - drag * w2 - (w0 * h1 - w1 * h0)
    inv = model.payload_inv_inertia
    a0 = inv[0, 0] * b0 + inv[0, 1] * b1 + inv[0, 2] * b2
    a1 = inv[1, 0] * b0 + inv[1, 1] * b1 + inv[1, 2] * b2
    a2 = inv[2, 0] * b0 + inv[2, 1] * b1 + inv[2, 2] * b2
    for a in range(3):
        ws.afree[3 + a] = R[a, 0] * a0 + R[a, 1] * a1 + R[a, 2] * a2
    cable_anchors(True, ppos, pvel, R, omega_body, model.payload_attach, ws.apos, ws.avel, ws.rho)


@kernel
def rigid_contact(model, st):
    """A rigid payload's contact with the floor at the step start: STICKING if a corner is
    at or below it and the body is still, SLIDING if one is and it moves, else AIRBORNE."""
    if not model.ground_enabled:
        return CONTACT_FREE
    R = st.payload_rotation
    corners = model.payload_corners
    for c in range(corners.shape[0]):
        z = st.payload_pos[2]
        z += R[2, 0] * corners[c, 0] + R[2, 1] * corners[c, 1] + R[2, 2] * corners[c, 2]
        if z <= model.ground_height + CONTACT_TOL_M:
            v = st.payload_vel
            still = v[0] * v[0] + v[1] * v[1] + v[2] * v[2] < STICK_SPEED * STICK_SPEED
            return CONTACT_STICKING if still else CONTACT_SLIDING
    return CONTACT_FREE

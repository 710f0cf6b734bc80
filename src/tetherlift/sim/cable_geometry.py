"""Geometry of the cables: where they hold the payload, their directions, spans and span
rates, their Jacobian rows, and whether a cable can move.

Cable i holds the payload at its anchor ``a_i = p_L + rho_i``, ``rho_i = R_L s_i`` the
world-frame arm of its attachment point ``s_i`` (payload body frame; zero for a point mass),
moving at ``p_L' + omega x rho_i`` (``omega`` the payload's world-frame angular velocity).
"""

import math

from tetherlift.jit import inline_kernel, kernel


@kernel
def cable_anchors(rigid, ppos, pvel, rotation, omega_body, attach, apos, avel, rho):
    """Anchors ``apos`` (n, 3) m, their velocities ``avel`` (n, 3) m/s and arms ``rho``
    (n, 3) m (world frame) of a payload at ``ppos`` (3,) m moving at ``pvel`` (3,) m/s; a
    rigid one (``rigid``) turned by ``rotation`` (3, 3, body to world) at ``omega_body`` (3,)
    rad/s (body frame), with attachment points ``attach`` (n, 3) m in its body frame."""
    n = apos.shape[0]
    w0 = w1 = w2 = 0.0
    if rigid:
        w0 = rotation[0, 0] * omega_body[0] + rotation[0, 1] * omega_body[1]
        w0 += rotation[0, 2] * omega_body[2]
        w1 = rotation[1, 0] * omega_body[0] + rotation[1, 1] * omega_body[1]
        w1 += rotation[1, 2] * omega_body[2]
        w2 = rotation[2, 0] * omega_body[0] + rotation[2, 1] * omega_body[1]
        w2 += rotation[2, 2] * omega_body[2]
    for i in range(n):
        if rigid:
            for c in range(3):
                rho[i, c] = (
                    rotation[c, 0] * attach[i, 0]
                    + rotation[c, 1] * attach[i, 1]
                    + rotation[c, 2] * attach[i, 2]
                )
        else:
            rho[i, 0] = rho[i, 1] = rho[i, 2] = 0.0
        r0, r1, r2 = rho[i, 0], rho[i, 1], rho[i, 2]
        apos[i, 0] = ppos[0] + r0
        apos[i, 1] = ppos[1] + r1
        apos[i, 2] = ppos[2] + r2
        avel[i, 0] = pvel[0] + w1 * r2 - w2 * r1
        avel[i, 1] = pvel[1] + w2 * r0 - w0 * r2
        avel[i, 2] = pvel[2] + w0 * r1 - w1 * r0


@kernel
def anchor_points(rigid, ppos, rotation, attach, out):
    """The cables' anchors ``out`` (n, 3) m: ``ppos + rotation attach_i`` for a rigid
    payload, ``ppos`` for a point mass."""
    for i in range(out.shape[0]):
        for c in range(3):
            out[i, c] = ppos[c]
            if rigid:
                for e in range(3):
                    out[i, c] += rotation[c, e] * attach[i, e]


@kernel
def cable_geometry(pos, vel, apos, avel, q, r, rdot):
    """Unit vectors q (n, 3) anchor -> UAV, distances r (n,) m, and rates r' (n,) m/s, for
    UAVs at ``pos`` moving at ``vel`` and cable anchors at ``apos`` moving at ``avel`` (all
    (n, 3))."""
    n = pos.shape[0]
    for i in range(n):
        d0 = pos[i, 0] - apos[i, 0]
        d1 = pos[i, 1] - apos[i, 1]
        d2 = pos[i, 2] - apos[i, 2]
        ri = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if ri < 1e-12:
            q[i, 0], q[i, 1], q[i, 2] = 0.0, 0.0, 1.0
            ri = 0.0
        else:
            q[i, 0], q[i, 1], q[i, 2] = d0 / ri, d1 / ri, d2 / ri
        r[i] = ri
        rdot[i] = (
            q[i, 0] * (vel[i, 0] - avel[i, 0])
            + q[i, 1] * (vel[i, 1] - avel[i, 1])
            + q[i, 2] * (vel[i, 2] - avel[i, 2])
        )


@kernel
def cable_jacobian(q, rho, rigid, J):
    """The payload's Jacobian rows J (n, 6) of the cables: ``q_i``, then (rigid body) the
    moment ``rho_i x q_i`` of a unit tension about the centre of mass (zero otherwise)."""
    n = q.shape[0]
    for i in range(n):
        J[i, 0] = q[i, 0]
        J[i, 1] = q[i, 1]
        J[i, 2] = q[i, 2]
        if rigid:
            J[i, 3] = rho[i, 1] * q[i, 2] - rho[i, 2] * q[i, 1]
            J[i, 4] = rho[i, 2] * q[i, 0] - rho[i, 0] * q[i, 2]
            J[i, 5] = rho[i, 0] * q[i, 1] - rho[i, 1] * q[i, 0]


@kernel
def is_movable(J, k, i, comp_i, WL):
    """Whether cable i can move at all: its Delassus diagonal comp_i + J_i . W_L J_i > 0."""
    jwj = 0.0
    for a in range(k):
        for c in range(k):
            jwj += J[i, a] * WL[a, c] * J[i, c]
    return comp_i + jwj > 1e-15


@inline_kernel
def cables_at(pos, vel, rigid, ws):
    """The cables' directions, spans, rates (:func:`cable_geometry`) and Jacobian rows
    (:func:`cable_jacobian`) into the workspace ``ws``, for UAVs at ``pos`` moving at ``vel``
    (n, 3) and the anchors, arms already in ``ws.apos``, ``ws.avel``, ``ws.rho``."""
    cable_geometry(pos, vel, ws.apos, ws.avel, ws.q, ws.r, ws.rdot)
    cable_jacobian(ws.q, ws.rho, rigid, ws.J)

"""Translational dynamics of the UAVs and the payload, coupled through the cables, and the
payload's rotation when it is a rigid body.

Equations (world frame, z up, T_i pointing from the payload to UAV i, ``lam_i = |T_i|``)::

    m_i  a_i = u_i b_i + m_i g + f_ext_i - lam_i q_i          (UAV i, b_i = R_i e3)
    m_L  a_L = m_L g + f_contact + sum_i lam_i q_i             (payload)
    I_L omega' = tau_contact - omega x I_L omega + sum_i rho_i x lam_i q_i   (rigid payload)

A rigid payload's cable i is attached at ``s_i`` in its body frame, at the arm
``rho_i = R_L s_i`` from its centre of mass (:mod:`tetherlift.sim.cable_geometry`); the
cable problem is then the same with the payload's 6-row Jacobian ``(q_i, rho_i x q_i)`` and
its 6 x 6 inverse mass and world-frame inverse inertia ``R_L I_L^-1 R_L^T``
(:mod:`tetherlift.sim.cable_lcp`), and its attitude, a unit quaternion with body rates, is
integrated with the rest (Euler's equation in the body frame, the quaternion renormalised
after each step). A point mass is the same with ``rho_i = 0`` and 3 rows.

Inextensible cables: a cable within ``capture_gap_m`` of its length is a candidate for the
unilateral constraint ``phi_i = r_i - l_i <= 0`` (``r_i = |p_i - p_L|``). Its distance
acceleration is ``r_i'' = q_i . (a_i - a_L) + (|v_i - v_L|^2 - r_i'^2) / r_i``, linear in the
multipliers: ``r'' = b - A lam``, with ``A`` the structured Delassus matrix of
:mod:`tetherlift.sim.cable_lcp`. The tensions solve the complementarity problem

    lam >= 0,   -(phi'' + 2 alpha phi' + alpha^2 phi) >= 0,   complementary,

i.e. the Udwadia-Kalaba multipliers of the active set, chosen so that no cable pushes, with a
Baumgarte term (``alpha = model.stabilization_rate``) that is zero on a taut cable
(phi = phi' = 0) and lets a cable a hair short of its length, bouncing in a corner of the
feasible set, settle onto it instead of chattering between impacts.

After each step: (1) over-stretch is removed by a mass-weighted position projection (same
matrix, preserves the centre of mass), (2) any cable at
its length and still lengthening gets an inelastic impulse from the velocity-level problem
(same matrix, conserves linear momentum): this is both the slack-to-taut impact and the
velocity-drift correction.

Elastic cables: ``lam_i = max(0, k_i (r_i - l_i) + c_i r_i')`` while ``r_i > l_i``, else 0.

Payload drag: ``-drag * v_L`` is added at every stage (zero by default), and an external
force on the payload (``ws.payload_push``, N) is held over the step.

Kinematic UAVs (``model.uav_inv_mass`` 0) follow the acceleration ``ws.accel_held`` whatever
the cables pull: thrust and extra force do not move them, and the cable problem sees them as
infinitely heavy (a UAV held still, or flown along a given trajectory).

Floor: a rigid payload touches it at the corners of its box (``payload_corners``), each a
stiff spring-damper below the floor (``contact_stiffness``, ``contact_damping``, from its
mass and the step: a resting body sinks about a tenth of a millimetre) with regularised
Coulomb friction; a body lifted off the floor leaves it when every corner is above it. A
point-mass payload in contact either sticks (payload inverse mass W_L = 0, when the needed
friction is within the Coulomb cone), slides (W_L = diag(1, 1, 0)/m_L with kinetic friction
mu N opposing the sliding velocity, N taken from the sticking trial at the step start), or
lifts off (N <= 0). A UAV at the floor whose non-cable force points down stands still
(its inverse mass is 0). The mode is chosen at each step start and held over the step.
"""

import math

from tetherlift.contracts import STATUS_OK, STATUS_TENSION_SOLVE
from tetherlift.jit import inline_kernel, kernel
from tetherlift.sim.cable_geometry import cable_anchors, cables_at, is_movable
from tetherlift.sim.cable_lcp import solve_workspace
from tetherlift.sim.params import CableModel
from tetherlift.sim.payload_body import (
    rigid_body_free,
    rigid_contact,
    set_payload_attitude,
    world_inverse_inertia,
)
from tetherlift.sim.projection import project_cables
from tetherlift.sim.state import (
    CONTACT_FREE,
    CONTACT_SLIDING,
    CONTACT_STICKING,
    CONTACT_TOL_M,
    STICK_SPEED,
)

INEXTENSIBLE = int(CableModel.INEXTENSIBLE)  # the kinds, as the kernels compare them
ELASTIC = int(CableModel.ELASTIC)
CONTACT_TOL_VEL = 1e-6


@inline_kernel
def _set_payload_inverse_mass(WL, mode, model, rotation):
    """The payload's inverse mass in its contact mode (and a rigid body's inverse inertia at
    ``rotation``) into ``WL`` (6, 6)."""
    mass, rigid, inv_inertia = model.payload_mass, model.payload_rigid, model.payload_inv_inertia
    for a in range(6):
        for c in range(6):
            WL[a, c] = 0.0
    inv = 1.0 / mass
    if mode == CONTACT_FREE or rigid:
        WL[0, 0] = WL[1, 1] = WL[2, 2] = inv
    elif mode == CONTACT_SLIDING:
        WL[0, 0] = WL[1, 1] = inv
    if rigid:
        world_inverse_inertia(inv_inertia, rotation, WL)


@kernel
def _uav_forces(model, thrust, bdir, f_ext, landed, force, comp):
    """Non-cable force on each UAV (N) and its compliance (1/kg: 0 when it stands on the floor
    or is kinematic)."""
    n = force.shape[0]
    for i in range(n):
        m = model.uav_mass[i]
        force[i, 0] = thrust[i] * bdir[i, 0] + f_ext[i, 0]
        force[i, 1] = thrust[i] * bdir[i, 1] + f_ext[i, 1]
        force[i, 2] = thrust[i] * bdir[i, 2] + f_ext[i, 2] - m * model.gravity
        comp[i] = 0.0 if landed[i] else model.uav_inv_mass[i]


@kernel
def _point_mass_free(ppos, pvel, payload_force, ws):
    """A point-mass payload: its acceleration without cable tension ``ws.afree`` (the first
    3) under ``payload_force`` (3,) N in the contact mode of ``ws.WL``, and the cables'
    anchors at the payload."""
    WL = ws.WL
    for a in range(3):
        ws.afree[a] = (
            WL[a, 0] * payload_force[0] + WL[a, 1] * payload_force[1] + WL[a, 2] * payload_force[2]
        )
    no_arms = ws.rho  # a point mass has no attachment points: unread
    cable_anchors(False, ppos, pvel, ws.srot, pvel, no_arms, ws.apos, ws.avel, ws.rho)


@kernel
def cable_tensions(model, pos, vel, force, landed, cand, ws, lam, omega_body):
    """Tension magnitudes lam (n,) N at one instant, for either cable model.

    ``force`` (n, 3) N is the non-cable force on each UAV; the payload's side is in the
    workspace: the anchors ``ws.apos``, ``ws.avel``, arms ``ws.rho``, its acceleration without
    tension ``ws.afree`` and inverse mass ``ws.WL`` (see :func:`_point_mass_free` and
    :func:`~tetherlift.sim.payload_body.rigid_body_free`), with ``omega_body`` (3,) rad/s its
    body rates (rigid body).
    Returns the LCP pivot count (-1 if the pivot limit was hit); 0 for elastic cables.
    """
    n = pos.shape[0]
    q, r, rdot = ws.q, ws.r, ws.rdot
    rigid = model.payload_rigid
    cables_at(pos, vel, rigid, ws)
    if model.cable_model == ELASTIC:
        for i in range(n):
            stretch = r[i] - model.cable_length[i]
            if stretch > 0.0:
                lam[i] = max(
                    0.0, model.cable_stiffness[i] * stretch + model.cable_damping[i] * rdot[i]
                )
            else:
                lam[i] = 0.0
        return 0
    k = 6 if model.payload_rigid else 3  # the payload's DOFs
    R = ws.srot
    w0 = w1 = w2 = 0.0
    if rigid:  # world-frame angular velocity, for the anchors' centripetal acceleration
        w0 = R[0, 0] * omega_body[0] + R[0, 1] * omega_body[1] + R[0, 2] * omega_body[2]
        w1 = R[1, 0] * omega_body[0] + R[1, 1] * omega_body[1] + R[1, 2] * omega_body[2]
        w2 = R[2, 0] * omega_body[0] + R[2, 1] * omega_body[1] + R[2, 2] * omega_body[2]
    any_cand = False
    for i in range(n):
        ws.comp[i] = 0.0 if landed[i] else model.uav_inv_mass[i]
        ws.active[i] = False
        if not cand[i]:
            ws.rhs[i] = 0.0
            continue
        q0, q1, q2 = q[i, 0], q[i, 1], q[i, 2]
        dv0 = vel[i, 0] - ws.avel[i, 0]
        dv1 = vel[i, 1] - ws.avel[i, 1]
        dv2 = vel[i, 2] - ws.avel[i, 2]
        centripetal = (dv0 * dv0 + dv1 * dv1 + dv2 * dv2 - rdot[i] * rdot[i]) / max(r[i], 1e-12)
        free = 0.0
        for a in range(k):
            free += ws.J[i, a] * ws.afree[a]
        if rigid:  # the anchor's own centripetal acceleration, omega x (omega x rho)
            r0, r1, r2 = ws.rho[i, 0], ws.rho[i, 1], ws.rho[i, 2]
            c0 = w1 * r2 - w2 * r1
            c1 = w2 * r0 - w0 * r2
            c2 = w0 * r1 - w1 * r0
            free += q0 * (w1 * c2 - w2 * c1) + q1 * (w2 * c0 - w0 * c2) + q2 * (w0 * c1 - w1 * c0)
        alpha = model.stabilization_rate
        held = ws.accel_held  # a kinematic UAV's own acceleration (0 for the others)
        ws.rhs[i] = (
            ws.comp[i] * (q0 * force[i, 0] + q1 * force[i, 1] + q2 * force[i, 2])
            + (q0 * held[i, 0] + q1 * held[i, 1] + q2 * held[i, 2])
            - free
            + centripetal
            + 2.0 * alpha * rdot[i]
            + alpha * alpha * (r[i] - model.cable_length[i])
        )
        any_cand = True
    if not any_cand:
        for i in range(n):
            lam[i] = 0.0
        return 0
    return solve_workspace(ws, k, lam)


@kernel
def _accelerations(model, force, landed, ws, lam, acc, pacc, prot, dprot):
    """UAV accelerations acc (n, 3) and payload acceleration pacc (3,), m/s^2; for a rigid
    payload at the stage quaternion and body rates ``prot`` (7,), their derivatives
    ``dprot`` (7,)."""
    n = force.shape[0]
    q = ws.q
    k = 6 if model.payload_rigid else 3  # the payload's DOFs
    s = ws.z[0]  # sum_i lam_i J_i
    for a in range(k):
        s[a] = 0.0
    for i in range(n):
        li = lam[i]
        for a in range(k):
            s[a] += li * ws.J[i, a]
        if landed[i]:
            acc[i, 0] = acc[i, 1] = acc[i, 2] = 0.0
        else:  # a kinematic UAV has inv 0 and follows its held acceleration
            inv = model.uav_inv_mass[i]
            acc[i, 0] = (force[i, 0] - li * q[i, 0]) * inv + ws.accel_held[i, 0]
            acc[i, 1] = (force[i, 1] - li * q[i, 1]) * inv + ws.accel_held[i, 1]
            acc[i, 2] = (force[i, 2] - li * q[i, 2]) * inv + ws.accel_held[i, 2]
    WL = ws.WL
    for a in range(3):
        pacc[a] = ws.afree[a] + WL[a, 0] * s[0] + WL[a, 1] * s[1] + WL[a, 2] * s[2]
    if not model.payload_rigid:
        return
    alpha = ws.z[1]
    for a in range(3):
        alpha[a] = ws.afree[3 + a]
        for c in range(3):
            alpha[a] += WL[3 + a, 3 + c] * s[3 + c]
    R = ws.srot
    w, x, y, z = prot[0], prot[1], prot[2], prot[3]
    o0, o1, o2 = prot[4], prot[5], prot[6]
    dprot[0] = 0.5 * (-x * o0 - y * o1 - z * o2)
    dprot[1] = 0.5 * (w * o0 + y * o2 - z * o1)
    dprot[2] = 0.5 * (w * o1 - x * o2 + z * o0)
    dprot[3] = 0.5 * (w * o2 + x * o1 - y * o0)
    for a in range(3):  # omega_b' = R^T alpha (world)
        dprot[4 + a] = R[0, a] * alpha[0] + R[1, a] * alpha[1] + R[2, a] * alpha[2]


@inline_kernel
def payload_side(model, ppos, pvel, prot, payload_force, ws):
    """The payload's side of the cable problem at one instant (anchors, arms, inverse mass,
    acceleration without tension: see :func:`cable_tensions`), a rigid body at the
    quaternion and body rates ``prot`` (7,)."""
    if model.payload_rigid:
        rigid_body_free(model, ppos, pvel, prot[:4], prot[4:], payload_force, ws)
    else:
        _point_mass_free(ppos, pvel, payload_force, ws)


@inline_kernel  # inlined into the step (its tuples' copies cost more than its work)
def _select_contacts(model, st, thrust, f_ext, ws):
    """Choose the floor contact of every UAV and of the payload for this step (see module doc).

    Sets ``st.uav_on_ground``, ``st.payload_contact``, ``ws.WL``, ``ws.payload_force`` and the
    candidate cables ``ws.cand``; zeroes the velocities that the chosen contacts hold still.
    """
    n = st.uav_pos.shape[0]
    pos, vel = st.uav_pos, st.uav_vel
    ppos, pvel = st.payload_pos, st.payload_vel
    landed = st.uav_on_ground
    zg = model.ground_height
    _uav_forces(model, thrust, ws.thrust_dir[0], f_ext, landed, ws.force, ws.comp)
    for i in range(n):
        landed[i] = (
            model.ground_enabled
            and model.uav_inv_mass[i] > 0.0  # a kinematic UAV never lands
            and pos[i, 2] <= zg + CONTACT_TOL_M
            and vel[i, 2] <= CONTACT_TOL_VEL
            and ws.force[i, 2] <= 0.0
        )
        if landed[i]:
            vel[i, 0] = vel[i, 1] = vel[i, 2] = 0.0
    mL = model.payload_mass
    ws.payload_force[0] = ws.payload_push[0]
    ws.payload_force[1] = ws.payload_push[1]
    ws.payload_force[2] = ws.payload_push[2] - mL * model.gravity
    _pack_payload_rotation(st.payload_quat, st.payload_omega, ws.prot0)
    if model.payload_rigid:  # its corners touch the floor as springs: no mode to choose
        st.payload_contact[0] = rigid_contact(model, st)
        _set_payload_inverse_mass(ws.WL, CONTACT_FREE, model, st.payload_rotation)
        payload_side(model, ppos, pvel, ws.prot0, ws.payload_force, ws)
        cables_at(pos, vel, model.payload_rigid, ws)
        _tension_candidates(model, landed, ws)
        return
    mode = CONTACT_FREE
    if model.ground_enabled and ppos[2] <= zg + CONTACT_TOL_M and pvel[2] <= CONTACT_TOL_VEL:
        # Trial: the payload held still by the floor.
        _set_payload_inverse_mass(ws.WL, CONTACT_STICKING, model, st.payload_rotation)
        _point_mass_free(ppos, pvel, ws.payload_force, ws)
        cables_at(pos, vel, model.payload_rigid, ws)
        _tension_candidates(model, landed, ws)
        cable_tensions(model, pos, vel, ws.force, landed, ws.cand, ws, ws.lam, pvel)
        f0 = ws.payload_force[0]
        f1 = ws.payload_force[1]
        f2 = ws.payload_force[2]
        for i in range(n):
            f0 += ws.lam[i] * ws.q[i, 0]
            f1 += ws.lam[i] * ws.q[i, 1]
            f2 += ws.lam[i] * ws.q[i, 2]
        normal = -f2
        if normal > 0.0:
            mu = model.ground_friction
            speed = math.sqrt(pvel[0] * pvel[0] + pvel[1] * pvel[1])
            pull = math.sqrt(f0 * f0 + f1 * f1)
            if speed < STICK_SPEED and pull <= mu * normal:
                mode = CONTACT_STICKING
                pvel[0] = pvel[1] = pvel[2] = 0.0
            else:
                mode = CONTACT_SLIDING
                pvel[2] = 0.0
                if speed >= STICK_SPEED:
                    ws.payload_force[0] = -mu * normal * pvel[0] / speed
                    ws.payload_force[1] = -mu * normal * pvel[1] / speed
                else:
                    ws.payload_force[0] = -mu * normal * f0 / pull
                    ws.payload_force[1] = -mu * normal * f1 / pull
    st.payload_contact[0] = mode
    _set_payload_inverse_mass(ws.WL, mode, model, st.payload_rotation)
    _point_mass_free(ppos, pvel, ws.payload_force, ws)
    cables_at(pos, vel, False, ws)
    _tension_candidates(model, landed, ws)


@kernel
def _pack_payload_rotation(quat, omega, prot):
    """The payload's quaternion ``quat`` (4,) and body rates ``omega`` (3,) into ``prot``
    (7,)."""
    for a in range(4):
        prot[a] = quat[a]
    for a in range(3):
        prot[4 + a] = omega[a]


@kernel
def _tension_candidates(model, landed, ws):
    """Cables that may carry tension this step: within capture_gap_m of their length and not
    held still at both ends. Needs ws.q, ws.r, ws.rdot and ws.J."""
    n = ws.r.shape[0]
    k = 6 if model.payload_rigid else 3  # the payload's DOFs
    for i in range(n):
        comp = 0.0 if landed[i] else model.uav_inv_mass[i]
        ws.cand[i] = (
            model.cable_model == INEXTENSIBLE
            and ws.r[i] >= model.cable_length[i] - model.capture_gap_m
            and is_movable(ws.J, k, i, comp, ws.WL)
        )


@kernel
def _enforce_floor(model, st, sliding_vel_before):
    """Keep bodies above the floor; stop a sliding payload whose friction reversed it. (A
    rigid payload's corners are held by their contact springs instead.)"""
    zg = model.ground_height
    n = st.uav_pos.shape[0]
    for i in range(n):
        if st.uav_pos[i, 2] < zg and model.uav_inv_mass[i] > 0.0:  # kinematic: as it is told
            st.uav_pos[i, 2] = zg
            st.uav_vel[i, 0] = st.uav_vel[i, 1] = st.uav_vel[i, 2] = 0.0
    if model.payload_rigid:
        return
    if st.payload_pos[2] < zg:
        st.payload_pos[2] = zg
        if st.payload_vel[2] < 0.0:
            st.payload_vel[2] = 0.0
    if st.payload_contact[0] == CONTACT_SLIDING:
        dot = st.payload_vel[0] * sliding_vel_before[0] + st.payload_vel[1] * sliding_vel_before[1]
        if dot < 0.0:
            st.payload_vel[0] = st.payload_vel[1] = 0.0


@inline_kernel  # inlined into the step: a call copied its three big tuples (1.5 times slower)
def translation_step(model, st, thrust, f_ext, h, ws):
    """Advance UAV and payload positions and velocities (and a rigid payload's attitude and
    body rates) by ``h`` seconds with RK4, in place.

    ``thrust`` (n,) N is the saturated collective thrust, ``ws.thrust_dir`` (4, n, 3) the thrust
    directions at the RK4 stage points, ``f_ext`` (n, 3) N extra world-frame forces on the UAVs.
    Leaves the RK4-weighted mean tension magnitude of the step in ``ws.lam_avg`` (N). Returns
    STATUS_TENSION_SOLVE if a tension solve hit its pivot limit, else STATUS_OK.
    """
    n = st.uav_pos.shape[0]
    _select_contacts(model, st, thrust, f_ext, ws)
    landed = st.uav_on_ground
    rigid = model.payload_rigid
    for i in range(n):
        for c in range(3):
            ws.pos0[i, c] = st.uav_pos[i, c]
            ws.vel0[i, c] = st.uav_vel[i, c]
        ws.lam_avg[i] = 0.0
    for c in range(3):
        ws.pl0[0, c] = st.payload_pos[c]
        ws.pl0[1, c] = st.payload_vel[c]
    status = STATUS_OK
    weights = (1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)
    for s in range(4):
        a = 0.0 if s == 0 else (h if s == 3 else 0.5 * h)
        for i in range(n):
            for c in range(3):
                ws.spos[i, c] = ws.pos0[i, c] + a * ws.kpos[s - 1, i, c] if s else ws.pos0[i, c]
                ws.svel[i, c] = ws.vel0[i, c] + a * ws.kvel[s - 1, i, c] if s else ws.vel0[i, c]
        for c in range(3):
            ws.spl[0, c] = ws.pl0[0, c] + a * ws.kpl[s - 1, 0, c] if s else ws.pl0[0, c]
            ws.spl[1, c] = ws.pl0[1, c] + a * ws.kpl[s - 1, 1, c] if s else ws.pl0[1, c]
        if rigid:
            for c in range(7):
                ws.sprot[c] = ws.prot0[c] + a * ws.kprot[s - 1, c] if s else ws.prot0[c]
        _uav_forces(model, thrust, ws.thrust_dir[s], f_ext, landed, ws.force, ws.comp)
        for c in range(3):
            airspeed = st.wind[c] - ws.spl[1, c]
            ws.stage_payload_force[c] = ws.payload_force[c] + model.payload_drag * airspeed
        payload_side(model, ws.spl[0], ws.spl[1], ws.sprot, ws.stage_payload_force, ws)
        if (
            cable_tensions(
                model, ws.spos, ws.svel, ws.force, landed, ws.cand, ws, ws.lam, ws.sprot[4:]
            )
            < 0
        ):
            status = STATUS_TENSION_SOLVE
        _accelerations(
            model, ws.force, landed, ws, ws.lam, ws.kvel[s], ws.kpl[s, 1], ws.sprot, ws.kprot[s]
        )
        for i in range(n):
            ws.lam_avg[i] += weights[s] * ws.lam[i]
            for c in range(3):
                ws.kpos[s, i, c] = ws.svel[i, c]
        for c in range(3):
            ws.kpl[s, 0, c] = ws.spl[1, c]
    for i in range(n):
        for c in range(3):
            st.uav_pos[i, c] = ws.pos0[i, c] + h * (
                weights[0] * ws.kpos[0, i, c]
                + weights[1] * ws.kpos[1, i, c]
                + weights[2] * ws.kpos[2, i, c]
                + weights[3] * ws.kpos[3, i, c]
            )
            st.uav_vel[i, c] = ws.vel0[i, c] + h * (
                weights[0] * ws.kvel[0, i, c]
                + weights[1] * ws.kvel[1, i, c]
                + weights[2] * ws.kvel[2, i, c]
                + weights[3] * ws.kvel[3, i, c]
            )
    for c in range(3):
        st.payload_pos[c] = ws.pl0[0, c] + h * (
            weights[0] * ws.kpl[0, 0, c]
            + weights[1] * ws.kpl[1, 0, c]
            + weights[2] * ws.kpl[2, 0, c]
            + weights[3] * ws.kpl[3, 0, c]
        )
        st.payload_vel[c] = ws.pl0[1, c] + h * (
            weights[0] * ws.kpl[0, 1, c]
            + weights[1] * ws.kpl[1, 1, c]
            + weights[2] * ws.kpl[2, 1, c]
            + weights[3] * ws.kpl[3, 1, c]
        )
    if rigid:
        for c in range(7):
            value = ws.prot0[c] + h * (
                weights[0] * ws.kprot[0, c]
                + weights[1] * ws.kprot[1, c]
                + weights[2] * ws.kprot[2, c]
                + weights[3] * ws.kprot[3, c]
            )
            if c < 4:
                st.payload_quat[c] = value
            else:
                st.payload_omega[c - 4] = value
        set_payload_attitude(st.payload_quat, st.payload_rotation)
    if model.ground_enabled:
        _enforce_floor(model, st, ws.pl0[1])
    if model.cable_model == INEXTENSIBLE:
        project_cables(model, st, ws)
        if model.ground_enabled:
            _enforce_floor(model, st, ws.pl0[1])
    else:
        for i in range(n):
            st.impulse[i] = 0.0
    return status

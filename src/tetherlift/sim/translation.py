"""Translational dynamics of the UAVs and the payload, coupled through the cables.

Equations (world frame, z up, T_i pointing from the payload to UAV i, ``lam_i = |T_i|``)::

    m_i  a_i = u_i b_i + m_i g + f_ext_i - lam_i q_i          (UAV i, b_i = R_i e3)
    m_L  a_L = m_L g + f_contact + sum_i lam_i q_i             (payload)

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

Floor: the payload in contact either sticks (payload inverse mass W_L = 0, when the needed
friction is within the Coulomb cone), slides (W_L = diag(1, 1, 0)/m_L with kinetic friction
mu N opposing the sliding velocity, N taken from the sticking trial at the step start), or
lifts off (N <= 0). A UAV at the floor whose non-cable force points down stands still
(its inverse mass is 0). The mode is chosen at each step start and held over the step.
"""

import math

from tetherlift.jit import kernel
from tetherlift.sim.cable_geometry import cable_geometry, is_movable
from tetherlift.sim.cable_lcp import solve_cable_lcp
from tetherlift.sim.params import CableModel
from tetherlift.sim.projection import project_cables
from tetherlift.sim.state import PayloadContact

INEXTENSIBLE = int(CableModel.INEXTENSIBLE)  # the kinds, as the kernels compare them
ELASTIC = int(CableModel.ELASTIC)
CONTACT_FREE = int(PayloadContact.AIRBORNE)
CONTACT_SLIDING = int(PayloadContact.SLIDING)
CONTACT_STICKING = int(PayloadContact.STICKING)
CONTACT_TOL_M = 1e-9
CONTACT_TOL_VEL = 1e-6
STICK_SPEED = 1e-4  # m/s: below this sliding speed the payload may stick


@kernel
def _set_payload_inverse_mass(WL, mode, payload_mass):
    for a in range(3):
        for c in range(3):
            WL[a, c] = 0.0
    if mode == CONTACT_FREE:
        WL[0, 0] = WL[1, 1] = WL[2, 2] = 1.0 / payload_mass
    elif mode == CONTACT_SLIDING:
        WL[0, 0] = WL[1, 1] = 1.0 / payload_mass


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
def cable_tensions(model, pos, vel, ppos, pvel, force, payload_force, landed, cand, ws, lam):
    """Tension magnitudes lam (n,) N at one instant, for either cable model.

    ``force`` (n, 3) and ``payload_force`` (3,) are the non-cable forces (N); ``ws.WL`` is the
    payload's inverse mass in the current contact mode. Returns the LCP pivot count (-1 if the
    pivot limit was hit); 0 for elastic cables.
    """
    n = pos.shape[0]
    q, r, rdot = ws.q, ws.r, ws.rdot
    cable_geometry(pos, vel, ppos, pvel, q, r, rdot)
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
    WL = ws.WL
    wf0 = WL[0, 0] * payload_force[0] + WL[0, 1] * payload_force[1] + WL[0, 2] * payload_force[2]
    wf1 = WL[1, 0] * payload_force[0] + WL[1, 1] * payload_force[1] + WL[1, 2] * payload_force[2]
    wf2 = WL[2, 0] * payload_force[0] + WL[2, 1] * payload_force[1] + WL[2, 2] * payload_force[2]
    any_cand = False
    for i in range(n):
        ws.comp[i] = 0.0 if landed[i] else model.uav_inv_mass[i]
        ws.active[i] = False
        if not cand[i]:
            ws.rhs[i] = 0.0
            continue
        q0, q1, q2 = q[i, 0], q[i, 1], q[i, 2]
        dv0 = vel[i, 0] - pvel[0]
        dv1 = vel[i, 1] - pvel[1]
        dv2 = vel[i, 2] - pvel[2]
        centripetal = (dv0 * dv0 + dv1 * dv1 + dv2 * dv2 - rdot[i] * rdot[i]) / max(r[i], 1e-12)
        alpha = model.stabilization_rate
        held = ws.accel_held  # a kinematic UAV's own acceleration (0 for the others)
        ws.rhs[i] = (
            ws.comp[i] * (q0 * force[i, 0] + q1 * force[i, 1] + q2 * force[i, 2])
            + (q0 * held[i, 0] + q1 * held[i, 1] + q2 * held[i, 2])
            - (q0 * wf0 + q1 * wf1 + q2 * wf2)
            + centripetal
            + 2.0 * alpha * rdot[i]
            + alpha * alpha * (r[i] - model.cable_length[i])
        )
        any_cand = True
    if not any_cand:
        for i in range(n):
            lam[i] = 0.0
        return 0
    return solve_cable_lcp(
        cand, q, ws.comp, WL, ws.rhs, lam, ws.slack, ws.active, ws.G, ws.dense, ws.index
    )


@kernel
def _accelerations(model, force, payload_force, landed, ws, lam, acc, pacc):
    """UAV accelerations acc (n, 3) and payload acceleration pacc (3,), m/s^2."""
    n = force.shape[0]
    q = ws.q
    s0 = payload_force[0]
    s1 = payload_force[1]
    s2 = payload_force[2]
    for i in range(n):
        li = lam[i]
        s0 += li * q[i, 0]
        s1 += li * q[i, 1]
        s2 += li * q[i, 2]
        if landed[i]:
            acc[i, 0] = acc[i, 1] = acc[i, 2] = 0.0
        else:  # a kinematic UAV has inv 0 and follows its held acceleration
            inv = model.uav_inv_mass[i]
            acc[i, 0] = (force[i, 0] - li * q[i, 0]) * inv + ws.accel_held[i, 0]
            acc[i, 1] = (force[i, 1] - li * q[i, 1]) * inv + ws.accel_held[i, 1]
            acc[i, 2] = (force[i, 2] - li * q[i, 2]) * inv + ws.accel_held[i, 2]
    WL = ws.WL
    for a in range(3):
        pacc[a] = WL[a, 0] * s0 + WL[a, 1] * s1 + WL[a, 2] * s2


@kernel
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
    cable_geometry(pos, vel, ppos, pvel, ws.q, ws.r, ws.rdot)
    mode = CONTACT_FREE
    if model.ground_enabled and ppos[2] <= zg + CONTACT_TOL_M and pvel[2] <= CONTACT_TOL_VEL:
        # Trial: the payload held still by the floor.
        _set_payload_inverse_mass(ws.WL, CONTACT_STICKING, mL)
        _tension_candidates(model, landed, ws)
        cable_tensions(
            model, pos, vel, ppos, pvel, ws.force, ws.payload_force, landed, ws.cand, ws, ws.lam
        )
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
    _set_payload_inverse_mass(ws.WL, mode, mL)
    _tension_candidates(model, landed, ws)


@kernel
def _tension_candidates(model, landed, ws):
    """Cables that may carry tension this step: within capture_gap_m of their length and not
    held still at both ends. Needs ws.q, ws.r, ws.rdot."""
    n = ws.r.shape[0]
    for i in range(n):
        comp = 0.0 if landed[i] else model.uav_inv_mass[i]
        ws.cand[i] = (
            model.cable_model == INEXTENSIBLE
            and ws.r[i] >= model.cable_length[i] - model.capture_gap_m
            and is_movable(ws.q, i, comp, ws.WL)
        )


@kernel
def _enforce_floor(model, st, sliding_vel_before):
    """Keep bodies above the floor; stop a sliding payload whose friction reversed it."""
    zg = model.ground_height
    n = st.uav_pos.shape[0]
    for i in range(n):
        if st.uav_pos[i, 2] < zg and model.uav_inv_mass[i] > 0.0:  # kinematic: as it is told
            st.uav_pos[i, 2] = zg
            st.uav_vel[i, 0] = st.uav_vel[i, 1] = st.uav_vel[i, 2] = 0.0
    if st.payload_pos[2] < zg:
        st.payload_pos[2] = zg
        if st.payload_vel[2] < 0.0:
            st.payload_vel[2] = 0.0
    if st.payload_contact[0] == CONTACT_SLIDING:
        dot = st.payload_vel[0] * sliding_vel_before[0] + st.payload_vel[1] * sliding_vel_before[1]
        if dot < 0.0:
            st.payload_vel[0] = st.payload_vel[1] = 0.0


@kernel
def translation_step(model, st, thrust, f_ext, h, ws):
    """Advance UAV and payload positions and velocities by ``h`` seconds with RK4, in place.

    ``thrust`` (n,) N is the saturated collective thrust, ``ws.thrust_dir`` (4, n, 3) the thrust
    directions at the RK4 stage points, ``f_ext`` (n, 3) N extra world-frame forces on the UAVs.
    Leaves the RK4-weighted mean tension magnitude of the step in ``ws.lam_avg`` (N). Returns
    -1 if a tension solve hit its pivot limit, else 0.
    """
    n = st.uav_pos.shape[0]
    _select_contacts(model, st, thrust, f_ext, ws)
    landed = st.uav_on_ground
    for i in range(n):
        for c in range(3):
            ws.pos0[i, c] = st.uav_pos[i, c]
            ws.vel0[i, c] = st.uav_vel[i, c]
        ws.lam_avg[i] = 0.0
    for c in range(3):
        ws.pl0[0, c] = st.payload_pos[c]
        ws.pl0[1, c] = st.payload_vel[c]
    status = 0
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
        _uav_forces(model, thrust, ws.thrust_dir[s], f_ext, landed, ws.force, ws.comp)
        for c in range(3):
            airspeed = st.wind[c] - ws.spl[1, c]
            ws.stage_payload_force[c] = ws.payload_force[c] + model.payload_drag * airspeed
        if (
            cable_tensions(
                model,
                ws.spos,
                ws.svel,
                ws.spl[0],
                ws.spl[1],
                ws.force,
                ws.stage_payload_force,
                landed,
                ws.cand,
                ws,
                ws.lam,
            )
            < 0
        ):
            status = -1
        _accelerations(
            model, ws.force, ws.stage_payload_force, landed, ws, ws.lam, ws.kvel[s], ws.kpl[s, 1]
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

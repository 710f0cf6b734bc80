"""After-step projections of the inextensible cables: over-stretch (positions) and
lengthening at full length (inelastic impulses), both as the structured cable LCP."""

from tetherlift.jit import inline_kernel
from tetherlift.sim.cable_geometry import cable_anchors, cables_at, is_movable
from tetherlift.sim.cable_lcp import solve_workspace
from tetherlift.sim.payload_body import turn_payload, world_inverse_inertia


@inline_kernel
def _geometry(model, st, ws):
    """The cables' anchors, directions, spans, rates and Jacobian rows at the state now (a
    rigid payload's inverse inertia at its attitude now)."""
    rigid = model.payload_rigid
    cable_anchors(
        rigid,
        st.payload_pos,
        st.payload_vel,
        st.payload_rotation,
        st.payload_omega,
        model.payload_attach,
        ws.apos,
        ws.avel,
        ws.rho,
    )
    cables_at(st.uav_pos, st.uav_vel, rigid, ws)
    if rigid:
        world_inverse_inertia(model.payload_inv_inertia, st.payload_rotation, ws.WL)


@inline_kernel  # inlined into the step, as translation_step is
def project_cables(model, st, ws):
    """Remove over-stretch (positions), then lengthening at full length (impulses).

    Both are the cable LCP with the step's compliances; position corrections move each body
    by its inverse mass (and a rigid payload's attitude by its inverse inertia) times the
    multiplier, so the centre of mass does not move, and the impulses are equal and
    opposite, so linear (and angular) momentum is conserved.
    """
    n = st.uav_pos.shape[0]
    landed = st.uav_on_ground
    k = 6 if model.payload_rigid else 3
    WL = ws.WL
    for _ in range(4):
        _geometry(model, st, ws)
        worst = 0.0
        for i in range(n):
            over = ws.r[i] - model.cable_length[i]
            ws.comp[i] = 0.0 if landed[i] else model.uav_inv_mass[i]
            ws.cand[i] = over > 0.0 and is_movable(ws.J, k, i, ws.comp[i], WL)
            ws.rhs[i] = over if ws.cand[i] else 0.0
            worst = max(worst, over)
        if worst <= 1e-13:
            break
        solve_workspace(ws, k, ws.lam)
        apply_multipliers(model, st, ws, ws.lam, st.uav_pos, st.payload_pos, True)
    _geometry(model, st, ws)
    any_cand = False
    for i in range(n):
        ws.comp[i] = 0.0 if landed[i] else model.uav_inv_mass[i]
        ws.cand[i] = (
            ws.r[i] >= model.cable_length[i] - 1e-9
            and ws.rdot[i] > 0.0
            and is_movable(ws.J, k, i, ws.comp[i], WL)
        )
        ws.rhs[i] = ws.rdot[i] if ws.cand[i] else 0.0
        any_cand = any_cand or ws.cand[i]
    if any_cand:
        solve_workspace(ws, k, st.impulse)
        apply_multipliers(model, st, ws, st.impulse, st.uav_vel, st.payload_vel, False)
    else:
        for i in range(n):
            st.impulse[i] = 0.0


@inline_kernel
def apply_multipliers(model, st, ws, x, uav, payload, positions):
    """uav_i -= comp_i x_i q_i and payload += W_L sum_i x_i q_i (``positions``: positions,
    else velocities); a rigid payload also turns by (positions) or changes its body rates by
    its world-frame inverse inertia times sum_i x_i rho_i x q_i."""
    n = ws.q.shape[0]
    q, WL = ws.q, ws.WL
    k = 6 if model.payload_rigid else 3
    s = ws.z[0]
    for a in range(k):
        s[a] = 0.0
    for i in range(n):
        xi = x[i]
        if xi != 0.0:
            for c in range(3):
                uav[i, c] -= ws.comp[i] * xi * q[i, c]
            for a in range(k):
                s[a] += xi * ws.J[i, a]
    for a in range(3):
        payload[a] += WL[a, 0] * s[0] + WL[a, 1] * s[1] + WL[a, 2] * s[2]
    if not model.payload_rigid:
        return
    turn = ws.z[1]
    for a in range(3):
        turn[a] = WL[3 + a, 3] * s[3] + WL[3 + a, 4] * s[4] + WL[3 + a, 5] * s[5]
    if positions:
        turn_payload(st.payload_quat, st.payload_rotation, turn[0], turn[1], turn[2])
        return
    R = st.payload_rotation
    for a in range(3):  # body rates change by R^T (world-frame change)
        st.payload_omega[a] += R[0, a] * turn[0] + R[1, a] * turn[1] + R[2, a] * turn[2]

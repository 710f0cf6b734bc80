"""After-step projections of the inextensible cables: over-stretch (positions) and
lengthening at full length (inelastic impulses), both as the structured cable LCP."""

from tetherlift.jit import kernel
from tetherlift.sim.cable_geometry import cable_geometry, is_movable
from tetherlift.sim.cable_lcp import solve_cable_lcp


@kernel
def project_cables(model, st, ws):
    """Remove over-stretch (positions), then lengthening at full length (impulses).

    Both are the cable LCP with the step's compliances; position corrections move each body
    by its inverse mass times the multiplier, so the centre of mass does not move, and the
    impulses are equal and opposite, so linear momentum is conserved.
    """
    n = st.uav_pos.shape[0]
    pos, vel = st.uav_pos, st.uav_vel
    ppos, pvel = st.payload_pos, st.payload_vel
    landed = st.uav_on_ground
    WL = ws.WL
    for _ in range(4):
        cable_geometry(pos, vel, ppos, pvel, ws.q, ws.r, ws.rdot)
        worst = 0.0
        for i in range(n):
            over = ws.r[i] - model.cable_length[i]
            ws.comp[i] = 0.0 if landed[i] else model.uav_inv_mass[i]
            ws.cand[i] = over > 0.0 and is_movable(ws.q, i, ws.comp[i], WL)
            ws.rhs[i] = over if ws.cand[i] else 0.0
            worst = max(worst, over)
        if worst <= 1e-13:
            break
        solve_cable_lcp(
            ws.cand,
            ws.q,
            ws.comp,
            WL,
            ws.rhs,
            ws.lam,
            ws.slack,
            ws.active,
            ws.G,
            ws.dense,
            ws.index,
        )
        apply_multipliers(ws.q, ws.comp, WL, ws.lam, pos, ppos)
    cable_geometry(pos, vel, ppos, pvel, ws.q, ws.r, ws.rdot)
    any_cand = False
    for i in range(n):
        ws.comp[i] = 0.0 if landed[i] else model.uav_inv_mass[i]
        ws.cand[i] = (
            ws.r[i] >= model.cable_length[i] - 1e-9
            and ws.rdot[i] > 0.0
            and is_movable(ws.q, i, ws.comp[i], WL)
        )
        ws.rhs[i] = ws.rdot[i] if ws.cand[i] else 0.0
        any_cand = any_cand or ws.cand[i]
    if any_cand:
        solve_cable_lcp(
            ws.cand,
            ws.q,
            ws.comp,
            WL,
            ws.rhs,
            st.impulse,
            ws.slack,
            ws.active,
            ws.G,
            ws.dense,
            ws.index,
        )
        apply_multipliers(ws.q, ws.comp, WL, st.impulse, vel, pvel)
    else:
        for i in range(n):
            st.impulse[i] = 0.0


@kernel
def apply_multipliers(q, comp, WL, x, uav, payload):
    """uav_i -= comp_i x_i q_i and payload += W_L sum_i x_i q_i (positions or velocities)."""
    n = q.shape[0]
    s0 = s1 = s2 = 0.0
    for i in range(n):
        xi = x[i]
        if xi != 0.0:
            for c in range(3):
                uav[i, c] -= comp[i] * xi * q[i, c]
            s0 += xi * q[i, 0]
            s1 += xi * q[i, 1]
            s2 += xi * q[i, 2]
    for a in range(3):
        payload[a] += WL[a, 0] * s0 + WL[a, 1] * s1 + WL[a, 2] * s2

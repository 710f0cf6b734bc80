"""The n-cable complementarity problem, solved in O(n) per pivot.

Every cable joins one UAV to the one payload, so the Delassus matrix of the cables has the
structure

    A = diag(d) + J W_L J^T,     A_ij = delta_ij d_i + J_i . (W_L J_j),

with ``J_i`` the payload's Jacobian row of cable i (k = 3 or 6 numbers: the unit vector
``q_i`` from the payload's attachment point to UAV i for a point mass; ``q_i`` and the
moment ``rho_i x q_i`` of its arm ``rho_i`` from the centre of mass for a rigid body),
``d_i = q_i . W_i q_i`` the UAV-side compliance (1/m_i for a flying UAV, 0 for one standing
on the ground) and ``W_L`` the payload's k x k inverse mass (I/m_L when free, a projection
when it rests on the ground; for a rigid body the world-frame inverse inertia below it).
``A`` is diagonal plus rank <= k, so the Woodbury identity in its push-through form

    A^-1 = D^-1 - D^-1 J W_L (I + J^T D^-1 J W_L)^-1 J^T D^-1

solves it with one k x k solve and two passes over the cables. It needs ``d_i > 0``; with a
UAV on the ground a dense solve of the (small) active set is used instead.

The same problem appears at three levels, always as ``w = A x - b >= 0, x >= 0, x . w = 0``:
tensions (``b`` = the cable's stretching acceleration with no tension, m/s^2), impulses
(``b`` = stretching velocity, m/s) and position corrections (``b`` = over-length, m). ``A`` is
symmetric positive definite on cables with ``A_ii > 0``, so the solution is unique; it is found
by block principal pivoting with a fall-back to Murty's least-index rule, which terminates for
such matrices.
"""

from tetherlift.jit import inline_kernel, kernel

MAX_PIVOTS = 200


@kernel
def eliminate(aug, m):
    """Solve the m x m system held with its right-hand side in ``aug`` (m, >= m + 1) by
    Gaussian elimination with partial pivoting, in place: column m holds the solution on
    return."""
    for col in range(m):
        piv = col
        best = abs(aug[col, col])
        for r in range(col + 1, m):
            if abs(aug[r, col]) > best:
                best = abs(aug[r, col])
                piv = r
        if piv != col:
            for c in range(m + 1):
                tmp = aug[col, c]
                aug[col, c] = aug[piv, c]
                aug[piv, c] = tmp
        inv = 1.0 / aug[col, col]
        for r in range(col + 1, m):
            f = aug[r, col] * inv
            if f != 0.0:
                for c in range(col, m + 1):
                    aug[r, c] -= f * aug[col, c]
    for r in range(m - 1, -1, -1):
        acc = aug[r, m]
        for c in range(r + 1, m):
            acc -= aug[r, c] * aug[c, m]
        aug[r, m] = acc / aug[r, r]


@kernel
def _solve3(G, z):
    """Solve the 3x3 system G r = z by Cramer's rule. Returns r as a 3-tuple."""
    a, b, c = G[0, 0], G[0, 1], G[0, 2]
    d, e, f = G[1, 0], G[1, 1], G[1, 2]
    g, h, k = G[2, 0], G[2, 1], G[2, 2]
    c00 = e * k - f * h
    c01 = f * g - d * k
    c02 = d * h - e * g
    det = a * c00 + b * c01 + c * c02
    inv = 1.0 / det
    r0 = (c00 * z[0] + (c * h - b * k) * z[1] + (b * f - c * e) * z[2]) * inv
    r1 = (c01 * z[0] + (a * k - c * g) * z[1] + (c * d - a * f) * z[2]) * inv
    r2 = (c02 * z[0] + (b * g - a * h) * z[1] + (a * e - b * d) * z[2]) * inv
    return r0, r1, r2


@kernel
def _solve_active_woodbury3(active, q, d, WL, b, x, G):
    """The point mass's case (k = 3) of :func:`_solve_active_woodbury`, unrolled: the hot
    path, 2.5 times faster than the loops. ``q`` (n, >= 3) holds the Jacobian rows, ``WL``
    (>= 3, >= 3) the inverse mass."""
    n = q.shape[0]
    z0 = z1 = z2 = 0.0
    s00 = s01 = s02 = s11 = s12 = s22 = 0.0
    for i in range(n):
        if active[i]:
            yi = b[i] / d[i]
            x[i] = yi
            q0, q1, q2 = q[i, 0], q[i, 1], q[i, 2]
            z0 += yi * q0
            z1 += yi * q1
            z2 += yi * q2
            inv = 1.0 / d[i]
            s00 += inv * q0 * q0
            s01 += inv * q0 * q1
            s02 += inv * q0 * q2
            s11 += inv * q1 * q1
            s12 += inv * q1 * q2
            s22 += inv * q2 * q2
        else:
            x[i] = 0.0
    # G = I + S W_L
    for c in range(3):
        G[0, c] = s00 * WL[0, c] + s01 * WL[1, c] + s02 * WL[2, c]
        G[1, c] = s01 * WL[0, c] + s11 * WL[1, c] + s12 * WL[2, c]
        G[2, c] = s02 * WL[0, c] + s12 * WL[1, c] + s22 * WL[2, c]
    G[0, 0] += 1.0
    G[1, 1] += 1.0
    G[2, 2] += 1.0
    r = _solve3(G, (z0, z1, z2))
    u0 = WL[0, 0] * r[0] + WL[0, 1] * r[1] + WL[0, 2] * r[2]
    u1 = WL[1, 0] * r[0] + WL[1, 1] * r[1] + WL[1, 2] * r[2]
    u2 = WL[2, 0] * r[0] + WL[2, 1] * r[1] + WL[2, 2] * r[2]
    for i in range(n):
        if active[i]:
            x[i] -= (q[i, 0] * u0 + q[i, 1] * u1 + q[i, 2] * u2) / d[i]


@kernel
def _solve_active_woodbury(active, J, k, d, WL, b, x, G, z):
    """x_S = A_SS^-1 b_S for the active set S (all d_i > 0); x = 0 elsewhere. ``G`` (6, 7)
    and ``z`` (2, 6) are scratch."""
    n = J.shape[0]
    for a in range(k):
        G[a, k] = 0.0  # the right-hand side J_S^T D^-1 b_S
        for c in range(k):
            G[a, c] = 0.0  # S = J_S^T D^-1 J_S, first
    for i in range(n):
        if active[i]:
            yi = b[i] / d[i]
            x[i] = yi
            inv = 1.0 / d[i]
            for a in range(k):
                G[a, k] += yi * J[i, a]
                ja = inv * J[i, a]
                for c in range(a, k):
                    G[a, c] += ja * J[i, c]
        else:
            x[i] = 0.0
    for a in range(k):
        for c in range(a):
            G[a, c] = G[c, a]
    # G = I + S W_L, row by row (each row of S is read before it is overwritten)
    for a in range(k):
        for c in range(k):
            acc = 0.0
            for e in range(k):
                acc += G[a, e] * WL[e, c]
            z[1, c] = acc
        for c in range(k):
            G[a, c] = z[1, c] + (1.0 if a == c else 0.0)
    eliminate(G, k)  # r = (I + S W_L)^-1 J_S^T D^-1 b_S, in column k
    for a in range(k):
        acc = 0.0
        for c in range(k):
            acc += WL[a, c] * G[c, k]
        z[1, a] = acc  # u = W_L r
    for i in range(n):
        if active[i]:
            acc = 0.0
            for a in range(k):
                acc += J[i, a] * z[1, a]
            x[i] -= acc / d[i]


@kernel
def _solve_active_dense(active, J, k, d, WL, b, x, dense, index):
    """x_S = A_SS^-1 b_S by Gaussian elimination with partial pivoting (any d_i >= 0)."""
    n = J.shape[0]
    m = 0
    for i in range(n):
        x[i] = 0.0
        if active[i]:
            index[m] = i
            m += 1
    for r in range(m):
        i = index[r]
        for c in range(m):
            j = index[c]
            acc = 0.0
            for a in range(k):
                wj = 0.0
                for e in range(k):
                    wj += WL[a, e] * J[j, e]
                acc += J[i, a] * wj
            dense[r, c] = acc
        dense[r, r] += d[i] + 1e-12
        dense[r, m] = b[i]
    eliminate(dense, m)
    for r in range(m):
        x[index[r]] = dense[r, m]


@kernel
def _apply_delassus3(q, d, WL, x, out):
    """The point mass's case (k = 3) of :func:`apply_delassus`, unrolled."""
    n = q.shape[0]
    s0 = s1 = s2 = 0.0
    for i in range(n):
        s0 += x[i] * q[i, 0]
        s1 += x[i] * q[i, 1]
        s2 += x[i] * q[i, 2]
    t0 = WL[0, 0] * s0 + WL[0, 1] * s1 + WL[0, 2] * s2
    t1 = WL[1, 0] * s0 + WL[1, 1] * s1 + WL[1, 2] * s2
    t2 = WL[2, 0] * s0 + WL[2, 1] * s1 + WL[2, 2] * s2
    for i in range(n):
        out[i] = d[i] * x[i] + q[i, 0] * t0 + q[i, 1] * t1 + q[i, 2] * t2


@kernel
def apply_delassus(J, k, d, WL, x, out, z):
    """out = A x for the cable Delassus matrix A (see module doc); leaves J^T x in z[0] and
    W_L J^T x in z[1] (``z`` (2, 6) scratch)."""
    n = J.shape[0]
    for a in range(k):
        z[0, a] = 0.0
    for i in range(n):
        xi = x[i]
        if xi != 0.0:
            for a in range(k):
                z[0, a] += xi * J[i, a]
    for a in range(k):
        acc = 0.0
        for c in range(k):
            acc += WL[a, c] * z[0, c]
        z[1, a] = acc
    for i in range(n):
        acc = d[i] * x[i]
        for a in range(k):
            acc += J[i, a] * z[1, a]
        out[i] = acc


@kernel
def solve_cable_lcp(cand, J, k, d, WL, b, x, w, active, G, z, dense, index):
    """Solve ``w = A x - b >= 0, x >= 0, x . w = 0`` over the candidate cables ``cand``.

    Parameters
    ----------
    cand : (n,) bool, cables that may carry a multiplier; the others get x = 0 and are not
        checked. A candidate must have ``A_ii > 0``.
    J : (n, 6) the payload's Jacobian rows (the first k columns are used): the unit vector
        from the payload's attachment point to each UAV, then (rigid body) its moment.
    k : 3 (point mass) or 6 (rigid body).
    d : (n,) UAV-side compliances, 1/kg.
    WL : (6, 6) payload inverse mass (the first k x k), 1/kg and 1/(kg m^2).
    b : (n,) right-hand side (units of the level: m/s^2, m/s or m).
    x : (n,) out, the multipliers (N, N s or kg m).
    w : (n,) out, the complementary slack.
    active, G, z, dense, index : scratch, (n,) bool, (6, 7), (2, 6), (n, n + 1), (n,) int.

    Returns the number of pivots, or -1 if the pivot limit was hit (``x`` then holds the last
    iterate, clipped to be non-negative).
    """
    n = J.shape[0]
    use_dense = False
    scale = 1e-300
    for i in range(n):
        active[i] = cand[i]
        if cand[i]:
            if d[i] <= 0.0:
                use_dense = True
            if abs(b[i]) > scale:
                scale = abs(b[i])
    tol = 1e-13 * scale
    best = n + 1
    stall = 0
    for it in range(MAX_PIVOTS):
        if use_dense:
            _solve_active_dense(active, J, k, d, WL, b, x, dense, index)
        else:
            if k == 3:
                _solve_active_woodbury3(active, J, d, WL, b, x, G)
            else:
                _solve_active_woodbury(active, J, k, d, WL, b, x, G, z)
        if k == 3:
            _apply_delassus3(J, d, WL, x, w)
        else:
            apply_delassus(J, k, d, WL, x, w, z)
        xscale = 1e-300
        for i in range(n):
            if abs(x[i]) > xscale:
                xscale = abs(x[i])
        tol_x = 1e-13 * xscale
        violations = 0
        first = -1
        for i in range(n):
            if not cand[i]:
                w[i] = 0.0
                continue
            w[i] -= b[i]
            bad = (active[i] and x[i] < -tol_x) or ((not active[i]) and w[i] < -tol)
            if bad:
                violations += 1
                if first < 0:
                    first = i
        if violations == 0:
            for i in range(n):
                if x[i] < 0.0:
                    x[i] = 0.0
            return it
        if violations < best:
            best = violations
            stall = 0
        else:
            stall += 1
        if stall < 3:
            for i in range(n):
                if cand[i]:
                    if active[i] and x[i] < -tol_x:
                        active[i] = False
                    elif (not active[i]) and w[i] < -tol:
                        active[i] = True
        else:
            active[first] = not active[first]
    for i in range(n):
        if x[i] < 0.0:
            x[i] = 0.0
    return -1


@inline_kernel
def solve_workspace(ws, k, x):
    """:func:`solve_cable_lcp` on a :class:`~tetherlift.sim.layout.Workspace`: its candidates,
    Jacobian rows, compliances, inverse mass and right-hand side, into ``x``."""
    return solve_cable_lcp(
        ws.cand,
        ws.J,
        k,
        ws.comp,
        ws.WL,
        ws.rhs,
        x,
        ws.slack,
        ws.active,
        ws.G,
        ws.z,
        ws.dense,
        ws.index,
    )

"""The n-cable complementarity problem, solved in O(n) per pivot.

Every cable joins one UAV to the one payload, so the Delassus matrix of the cables has the
structure

    A = diag(d) + Q W_L Q^T,     A_ij = delta_ij d_i + q_i . (W_L q_j),

with ``q_i`` the unit vector from the payload to UAV i, ``d_i = q_i . W_i q_i`` the UAV-side
compliance (1/m_i for a flying UAV, 0 for one standing on the ground) and ``W_L`` the payload's
3x3 inverse mass (I/m_L when free, a projection when it rests on the ground). ``A`` is diagonal
plus rank <= 3, so the Woodbury identity in its push-through form

    A^-1 = D^-1 - D^-1 Q W_L (I + Q^T D^-1 Q W_L)^-1 Q^T D^-1

solves it with one 3x3 solve and two passes over the cables. It needs ``d_i > 0``; with a UAV
on the ground a dense solve of the (small) active set is used instead.

The same problem appears at three levels, always as ``w = A x - b >= 0, x >= 0, x . w = 0``:
tensions (``b`` = the cable's stretching acceleration with no tension, m/s^2), impulses
(``b`` = stretching velocity, m/s) and position corrections (``b`` = over-length, m). ``A`` is
symmetric positive definite on cables with ``A_ii > 0``, so the solution is unique; it is found
by block principal pivoting with a fall-back to Murty's least-index rule, which terminates for
such matrices.
"""

from tetherlift.jit import kernel

MAX_PIVOTS = 200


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
def _solve_active_woodbury(active, q, d, WL, b, x, G):
    """x_S = A_SS^-1 b_S for the active set S (all d_i > 0); x = 0 elsewhere."""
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
def _solve_active_dense(active, q, d, WL, b, x, dense, index):
    """x_S = A_SS^-1 b_S by Gaussian elimination with partial pivoting (any d_i >= 0)."""
    n = q.shape[0]
    k = 0
    for i in range(n):
        x[i] = 0.0
        if active[i]:
            index[k] = i
            k += 1
    for r in range(k):
        i = index[r]
        wq0 = WL[0, 0] * q[i, 0] + WL[0, 1] * q[i, 1] + WL[0, 2] * q[i, 2]
        wq1 = WL[1, 0] * q[i, 0] + WL[1, 1] * q[i, 1] + WL[1, 2] * q[i, 2]
        wq2 = WL[2, 0] * q[i, 0] + WL[2, 1] * q[i, 1] + WL[2, 2] * q[i, 2]
        for c in range(k):
            j = index[c]
            dense[r, c] = q[j, 0] * wq0 + q[j, 1] * wq1 + q[j, 2] * wq2
        dense[r, r] += d[i] + 1e-12
        dense[r, k] = b[i]
    for col in range(k):
        piv = col
        best = abs(dense[col, col])
        for r in range(col + 1, k):
            if abs(dense[r, col]) > best:
                best = abs(dense[r, col])
                piv = r
        if piv != col:
            for c in range(k + 1):
                tmp = dense[col, c]
                dense[col, c] = dense[piv, c]
                dense[piv, c] = tmp
        inv = 1.0 / dense[col, col]
        for r in range(col + 1, k):
            f = dense[r, col] * inv
            if f != 0.0:
                for c in range(col, k + 1):
                    dense[r, c] -= f * dense[col, c]
    for r in range(k - 1, -1, -1):
        acc = dense[r, k]
        for c in range(r + 1, k):
            acc -= dense[r, c] * x[index[c]]
        x[index[r]] = acc / dense[r, r]


@kernel
def apply_delassus(q, d, WL, x, out):
    """out = A x for the cable Delassus matrix A (see module doc). Returns Q^T x as a 3-tuple."""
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
    return s0, s1, s2


@kernel
def solve_cable_lcp(cand, q, d, WL, b, x, w, active, G, dense, index):
    """Solve ``w = A x - b >= 0, x >= 0, x . w = 0`` over the candidate cables ``cand``.

    Parameters
    ----------
    cand : (n,) bool, cables that may carry a multiplier; the others get x = 0 and are not
        checked. A candidate must have ``A_ii > 0``.
    q : (n, 3) unit vectors from the payload to each UAV.
    d : (n,) UAV-side compliances, 1/kg.
    WL : (3, 3) payload inverse mass, 1/kg.
    b : (n,) right-hand side (units of the level: m/s^2, m/s or m).
    x : (n,) out, the multipliers (N, N s or kg m).
    w : (n,) out, the complementary slack.
    active, G, dense, index : scratch, (n,) bool, (3, 3), (n, n + 1), (n,) int.

    Returns the number of pivots, or -1 if the pivot limit was hit (``x`` then holds the last
    iterate, clipped to be non-negative).
    """
    n = q.shape[0]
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
            _solve_active_dense(active, q, d, WL, b, x, dense, index)
        else:
            _solve_active_woodbury(active, q, d, WL, b, x, G)
        apply_delassus(q, d, WL, x, w)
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

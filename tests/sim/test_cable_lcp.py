"""The structured cable LCP solver against an independent dense solution."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import nnls

from tetherlift.sim.cable_lcp import apply_delassus, solve_cable_lcp


def dense_reference(q, d, WL, b):
    """Solve the SPD LCP w = A x - b >= 0, x >= 0, x.w = 0 as the QP
    min 1/2 x'Ax - b'x, x >= 0, i.e. NNLS on the Cholesky factor."""
    A = np.diag(d) + q @ WL @ q.T
    L = np.linalg.cholesky(A)
    x, _ = nnls(L.T, np.linalg.solve(L, b), maxiter=10_000)
    return x, A


def packed(q, WL):
    """The solver's (n, 6) Jacobian and (6, 6) inverse mass for k = 3 or 6 columns."""
    k = q.shape[1]
    J, W = np.zeros((len(q), 6)), np.zeros((6, 6))
    J[:, :k], W[:k, :k] = q, WL
    return J, k, W


def solve(q, d, WL, b, cand=None):
    n = len(b)
    cand = np.ones(n, bool) if cand is None else cand
    x, w = np.zeros(n), np.zeros(n)
    J, k, W = packed(q, WL)
    pivots = solve_cable_lcp(
        cand,
        J,
        k,
        d,
        W,
        b,
        x,
        w,
        np.zeros(n, bool),
        np.zeros((6, 7)),
        np.zeros((2, 6)),
        np.zeros((n, n + 1)),
        np.zeros(n, np.int64),
    )
    return x, w, pivots


@settings(max_examples=100, deadline=None)
@given(n=st.integers(3, 40), seed=st.integers(0, 2**32 - 1), grounded=st.booleans())
def test_a_rigid_payloads_six_rows_match_the_dense_qp(n, seed, grounded):
    """A rigid payload: each cable's row is (q_i, rho_i x q_i), its inverse mass the 6 x 6
    block of 1/m and the world-frame inverse inertia (a UAV on the ground: the dense path)."""
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 3))
    q[:, 2] = np.abs(q[:, 2]) + 0.1
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    rho = rng.normal(size=(n, 3)) * rng.uniform(0.05, 2.0)
    rows = np.hstack([q, np.cross(rho, q)])
    d = 1.0 / rng.uniform(0.5, 10.0, n)
    if grounded:
        d[rng.integers(n)] = 0.0
    half = rng.normal(size=(3, 3))
    inertia = half @ half.T + 0.1 * np.eye(3)
    WL = np.zeros((6, 6))
    WL[:3, :3] = np.eye(3) / rng.uniform(0.1, 20.0)
    WL[3:, 3:] = np.linalg.inv(inertia)
    b = rng.normal(size=n) * rng.uniform(0.1, 100.0)
    x, _, pivots = solve(rows, d, WL, b)
    assert pivots >= 0
    A = np.diag(d) + rows @ WL @ rows.T + (1e-12 * np.eye(n) if grounded else 0.0)
    L = np.linalg.cholesky(A)
    ref, _ = nnls(L.T, np.linalg.solve(L, b), maxiter=10_000)
    scale = np.abs(ref).max() + np.abs(b).max() / max(d.max(), 1e-300)
    np.testing.assert_allclose(x, ref, atol=1e-8 * scale)
    assert np.all(x >= 0.0)


@settings(max_examples=150, deadline=None)
@given(
    n=st.integers(3, 40),
    seed=st.integers(0, 2**32 - 1),
    contact=st.sampled_from(["free", "sliding"]),
)
def test_matches_dense_qp_and_is_complementary(n, seed, contact):
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 3))
    q[:, 2] = np.abs(q[:, 2]) + 0.1
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    d = 1.0 / rng.uniform(0.5, 10.0, n)
    mL = rng.uniform(0.1, 20.0)
    WL = np.eye(3) / mL if contact == "free" else np.diag([1.0, 1.0, 0.0]) / mL
    b = rng.normal(size=n) * rng.uniform(0.1, 100.0)
    x, _, pivots = solve(q, d, WL, b)
    assert pivots >= 0
    ref, A = dense_reference(q, d, WL, b)
    scale = np.abs(ref).max() + np.abs(b).max() / d.max()
    np.testing.assert_allclose(x, ref, atol=1e-9 * scale)
    slack = A @ x - b
    assert np.all(x >= 0.0)
    assert np.all(slack >= -1e-9 * (np.abs(b).max() + 1))
    assert abs(x @ slack) <= 1e-8 * (np.abs(b).max() + 1) * (np.abs(x).max() + 1)


def test_dense_path_with_a_uav_on_the_ground():
    """A zero UAV-side compliance (UAV standing still) takes the dense path; same answer."""
    rng = np.random.default_rng(3)
    q = rng.normal(size=(5, 3))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    d = np.array([0.25, 0.0, 0.25, 0.5, 0.25])
    WL = np.eye(3) / 2.0
    b = rng.normal(size=5)
    x, _, pivots = solve(q, d, WL, b)
    assert pivots >= 0
    A = np.diag(d) + q @ WL @ q.T + 1e-12 * np.eye(5)
    L = np.linalg.cholesky(A)
    ref, _ = nnls(L.T, np.linalg.solve(L, b))
    np.testing.assert_allclose(x, ref, atol=1e-8)


def test_non_candidates_get_zero_and_delassus_product_matches_matrix():
    rng = np.random.default_rng(7)
    q = rng.normal(size=(6, 3))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    d = np.full(6, 0.25)
    WL = np.eye(3) / 6.0
    b = np.abs(rng.normal(size=6))
    cand = np.array([True, False, True, True, False, True])
    x, _, _ = solve(q, d, WL, b, cand)
    assert x[1] == 0.0 and x[4] == 0.0
    out = np.zeros(6)
    J, k, W = packed(q, WL)
    apply_delassus(J, k, d, W, x, out, np.zeros((2, 6)))
    np.testing.assert_allclose(out, (np.diag(d) + q @ WL @ q.T) @ x, rtol=1e-14, atol=1e-14)


def wide_problem(seed):
    """A team of 3 to 60 cables with compliances and right-hand sides over decades."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 60))
    q = rng.normal(size=(n, 3))
    q[:, 2] = np.abs(q[:, 2]) + rng.uniform(0.0, 0.5)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    d = 1.0 / rng.uniform(0.5, 1e4, n) ** rng.uniform(0.5, 1.5)
    mL = rng.uniform(0.01, 50.0)
    WL = np.eye(3) / mL if rng.random() < 0.5 else np.diag([1.0, 1.0, 0.0]) / mL
    b = rng.normal(size=n) * 10 ** rng.uniform(-2, 3, n)
    return q, d, WL, b


@pytest.mark.parametrize("seed", [18, 20, 40])
def test_problems_where_block_pivoting_cycles_are_solved_by_the_single_pivot_fallback(seed):
    """These problems (found by search) make the block-pivoting sweep revisit active sets:
    without the solver's single-pivot fallback they end at the pivot limit."""
    q, d, WL, b = wide_problem(seed)
    x, _, pivots = solve(q, d, WL, b)
    assert pivots >= 0
    ref, _ = dense_reference(q, d, WL, b)
    np.testing.assert_allclose(x, ref, atol=1e-7 * (np.abs(ref).max() + 1e-12))

"""Where a payload may start: inside every cable's sphere.

Payload positions are feasible when ``|p_L - p_i| <= l_i`` for every cable: the intersection
of n balls, a convex set. Two questions about it are answered here without the dynamics:

* the nearest feasible point to a requested start (Dykstra's alternating projections, which
  converge to the Euclidean projection onto an intersection of convex sets), used to repair
  starts that the paper's rounded numbers over-stretch by millimetres;
* the lowest feasible point, where a payload hanging from UAVs held still comes to rest
  (a small convex program solved with SLSQP).
"""

import numpy as np
from scipy.optimize import minimize
from threadpoolctl import threadpool_limits

from tetherlift.errors import ConfigError


def _project_ball(x: np.ndarray, center: np.ndarray, radius: float) -> np.ndarray:
    d = x - center
    r = float(np.linalg.norm(d))
    return x if r <= radius else center + d * (radius / r)


def nearest_feasible_point(
    point: np.ndarray,
    centers: np.ndarray,
    radii: np.ndarray,
    iterations: int = 20000,
    tol: float = 1e-13,
) -> np.ndarray:
    """Euclidean projection of ``point`` (3,) onto the intersection of balls (centers (n, 3),
    radii (n,)), by Dykstra's algorithm. Raises ConfigError if the intersection is empty."""
    x = np.asarray(point, dtype=float).copy()
    n = len(radii)
    increments = np.zeros((n, 3))
    for _ in range(iterations):
        x_prev = x.copy()
        for i in range(n):
            y = x + increments[i]
            x_new = _project_ball(y, centers[i], radii[i])
            increments[i] = y - x_new
            x = x_new
        if np.linalg.norm(x - x_prev) < tol:
            break
    excess = np.linalg.norm(centers - x, axis=1) - radii
    if np.max(excess) > 1e-9:
        raise ConfigError(
            "initial positions: the cables' spheres do not intersect, no payload position "
            "keeps every cable within its length"
        )
    return x


def lowest_feasible_point(centers: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """The lowest point (3,) inside every ball: where a point mass hanging from fixed UAVs rests."""
    centers = np.asarray(centers, dtype=float)
    radii = np.asarray(radii, dtype=float)
    start = nearest_feasible_point(centers.mean(axis=0), centers, radii)
    cons = [
        {
            "type": "ineq",
            "fun": lambda x, c=c, r=r: r * r - float(np.dot(x - c, x - c)),
            "jac": lambda x, c=c: -2.0 * (x - c),
        }
        for c, r in zip(centers, radii, strict=True)
    ]
    # SLSQP's BLAS calls round differently with the number of BLAS threads (Dask's workers
    # run with one, a shell with all cores), and a flight amplifies a last-digit difference
    # of its start: one thread, so a mission gives the same numbers wherever it flies.
    with threadpool_limits(limits=1, user_api="blas"):
        res = minimize(
            lambda x: x[2],
            start,
            jac=lambda x: np.array([0.0, 0.0, 1.0]),
            constraints=cons,
            method="SLSQP",
            options={"ftol": 1e-14, "maxiter": 500},
        )
    return np.asarray(res.x, dtype=float)

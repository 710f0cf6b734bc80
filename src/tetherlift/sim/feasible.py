"""Where a payload may start: inside every cable's sphere.

Payload positions are feasible when ``|p_L - p_i| <= l_i`` for every cable: the intersection
of n balls, a convex set. Two questions about it are answered here without the dynamics:

* the nearest feasible point to a requested start (the Euclidean projection onto the
  intersection), used to repair starts that the paper's rounded numbers over-stretch by
  millimetres;
* the lowest feasible point, where a payload hanging from UAVs held still comes to rest;
* for a rigid payload, its hanging pose: the lowest centre of mass over its position and
  attitude with every attachment point inside its cable's ball.

The first two are small convex programs, the third a small smooth one from the level pose;
all are solved with scipy's SLSQP.
"""

import numpy as np
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation
from threadpoolctl import threadpool_limits

from tetherlift.errors import ConfigError


def _inside_every_ball(centers: np.ndarray, radii: np.ndarray) -> list[dict]:
    """SLSQP's constraints ``r_i^2 - |x - c_i|^2 >= 0``, with their gradients."""
    return [
        {
            "type": "ineq",
            "fun": lambda x, c=c, r=r: r * r - float(np.dot(x - c, x - c)),
            "jac": lambda x, c=c: -2.0 * (x - c),
        }
        for c, r in zip(centers, radii, strict=True)
    ]


def _slsqp(objective, gradient, start: np.ndarray, centers, radii) -> np.ndarray:
    # SLSQP's BLAS calls round differently with the number of BLAS threads (Dask's workers
    # run with one, a shell with all cores), and a flight amplifies a last-digit difference
    # of its start: one thread, so a mission gives the same numbers wherever it flies.
    with threadpool_limits(limits=1, user_api="blas"):
        res = minimize(
            objective,
            start,
            jac=gradient,
            constraints=_inside_every_ball(centers, radii),
            method="SLSQP",
            options={"ftol": 1e-15, "maxiter": 500},
        )
    return np.asarray(res.x, dtype=float)


def nearest_feasible_point(point: np.ndarray, centers: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Euclidean projection of ``point`` (3,) onto the intersection of balls (centers (n, 3),
    radii (n,)), a convex program solved with SLSQP. Raises ConfigError if the intersection
    is empty."""
    point = np.asarray(point, dtype=float)
    centers = np.asarray(centers, dtype=float)
    radii = np.asarray(radii, dtype=float)
    if np.all(np.linalg.norm(centers - point, axis=1) <= radii):
        return point.copy()
    x = _slsqp(
        lambda x: float(np.dot(x - point, x - point)),
        lambda x: 2.0 * (x - point),
        point,
        centers,
        radii,
    )
    excess = np.linalg.norm(centers - x, axis=1) - radii
    if np.max(excess) > 1e-9:
        raise ConfigError(_no_common_point(centers, radii))
    return x


def _no_common_point(centers: np.ndarray, radii: np.ndarray) -> str:
    """Why no point lies inside every ball: the two balls farthest apart, if any two miss
    each other (numbered from 1, as the UAVs and cables are), else all of them together."""
    gap = np.linalg.norm(centers[:, None] - centers[None], axis=2) - radii[:, None] - radii[None]
    i, j = np.unravel_index(int(np.argmax(gap)), gap.shape)
    if gap[i, j] > 0.0:
        i, j = min(i, j), max(i, j)
        return (
            f"uav_positions[{i}], uav_positions[{j}]: UAVs {i + 1} and {j + 1} start "
            f"{gap[i, j] + radii[i] + radii[j]:.4g} m apart, more than cables {i + 1} and "
            f"{j + 1} reach together ({radii[i] + radii[j]:.4g} m): no payload position is within "
            "reach of both"
        )
    return (
        "uav_positions, cables.lengths: no payload position keeps every cable within its "
        "length (each pair of cables reaches a common point, but not all of them at once)"
    )


def lowest_feasible_point(centers: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """The lowest point (3,) inside every ball: where a point mass hanging from fixed UAVs rests."""
    centers = np.asarray(centers, dtype=float)
    radii = np.asarray(radii, dtype=float)
    start = nearest_feasible_point(centers.mean(axis=0), centers, radii)
    return _slsqp(lambda x: x[2], lambda x: np.array([0.0, 0.0, 1.0]), start, centers, radii)


def hanging_pose(centers: np.ndarray, radii: np.ndarray, attachments: np.ndarray, level_start):
    """The pose of a rigid payload hanging at rest from UAVs held still at ``centers`` (n, 3)
    m on cables of ``radii`` (n,) m tied at ``attachments`` (n, 3) m (body frame): its centre
    of mass (3,) m and attitude quaternion (4,) (w, x, y, z), found from the level pose with
    its centre at ``level_start`` (3,) m."""
    centers = np.asarray(centers, dtype=float)
    radii = np.asarray(radii, dtype=float)
    attachments = np.asarray(attachments, dtype=float)

    def reach(x):  # >= 0: every attachment within its cable's length of its UAV
        anchors = x[:3] + Rotation.from_rotvec(x[3:]).apply(attachments)
        return radii**2 - np.sum((centers - anchors) ** 2, axis=1)

    with threadpool_limits(limits=1, user_api="blas"):
        res = minimize(
            lambda x: x[2],
            np.r_[level_start, 0.0, 0.0, 0.0],
            jac=lambda x: np.eye(6)[2],
            constraints={"type": "ineq", "fun": reach},
            method="SLSQP",
            options={"ftol": 1e-15, "maxiter": 500},
        )
    x = np.asarray(res.x, dtype=float)
    if np.min(reach(x)) < -1e-9:  # no better pose found: the level one is feasible
        return np.asarray(level_start, dtype=float), np.array([1.0, 0.0, 0.0, 0.0])
    return x[:3], Rotation.from_rotvec(x[3:]).as_quat(scalar_first=True)

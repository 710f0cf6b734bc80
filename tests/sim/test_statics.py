"""Static equilibrium: the payload settles where an independent static solution puts it, and
the tensions are the non-negative least-squares solution on the cable directions."""

import itertools

import numpy as np
import pytest
from scipy.optimize import nnls

from tests.conftest import PAPER_CABLES, PAPER_UAVS, Holder, ring
from tetherlift.sim import GRAVITY_M_S2, Cables, Payload, Simulator, UavTeam


def lowest_point_reference(centers, radii):
    """Lowest point inside every ball, by enumeration: the optimum lies on one, two or three
    sphere boundaries, so it is the lowest feasible candidate among the bottoms of single
    spheres, the bottoms of pairwise intersection circles and the triple intersection points.
    Independent of the package's SLSQP solution."""
    e3 = np.array([0.0, 0.0, 1.0])
    candidates = [c - r * e3 for c, r in zip(centers, radii, strict=True)]
    n = len(radii)
    for i, j in itertools.combinations(range(n), 2):
        d = np.linalg.norm(centers[j] - centers[i])
        u = (centers[j] - centers[i]) / d
        a = (d * d + radii[i] ** 2 - radii[j] ** 2) / (2 * d)
        if radii[i] ** 2 - a * a <= 0:
            continue
        rho = np.sqrt(radii[i] ** 2 - a * a)
        w = e3 - (e3 @ u) * u
        candidates.append(centers[i] + a * u - rho * w / np.linalg.norm(w))
    for i, j, k in itertools.combinations(range(n), 3):
        # |x - c|^2 = r^2 for three spheres: two linear equations plus one quadratic
        A = 2 * np.array([centers[j] - centers[i], centers[k] - centers[i]])
        b = np.array(
            [
                radii[i] ** 2 - radii[j] ** 2 + centers[j] @ centers[j] - centers[i] @ centers[i],
                radii[i] ** 2 - radii[k] ** 2 + centers[k] @ centers[k] - centers[i] @ centers[i],
            ]
        )
        x0 = np.linalg.lstsq(A, b, rcond=None)[0]
        line = np.cross(A[0], A[1])
        line /= np.linalg.norm(line)
        off = x0 - centers[i]
        bq, cq = off @ line, off @ off - radii[i] ** 2
        disc = bq * bq - cq
        if disc < 0:
            continue
        for t in (-bq - np.sqrt(disc), -bq + np.sqrt(disc)):
            candidates.append(x0 + t * line)
    feasible = [
        x for x in candidates if np.all(np.linalg.norm(centers - x, axis=1) <= radii + 1e-9)
    ]
    return min(feasible, key=lambda x: x[2])


CASES = {
    "n3-determinate": (ring(3, 2.0, 6.0) + [0.3, -0.2, 0.0], [4.0, 4.2, 4.1], 3.0),
    "n4-paper": (PAPER_UAVS, PAPER_CABLES, 6.0),
    "n6-uneven": (
        ring(6, 3.0, 8.0)
        + np.array(
            [[0, 0, 0.4], [0, 0, -0.3], [0, 0, 0.1], [0, 0, 0.0], [0, 0, 0.6], [0, 0, -0.2]]
        ),
        [5.0, 5.2, 4.8, 6.0, 5.5, 5.1],
        10.0,
    ),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_payload_settles_at_static_solution_with_nnls_tensions(case):
    uavs, lengths, mL = CASES[case]
    uavs = np.asarray(uavs, float)
    lengths = np.asarray(lengths, float)
    n = len(lengths)
    reference = lowest_point_reference(uavs, lengths)
    # start the payload well away from rest, inside all spheres
    start = reference + np.array([0.15, -0.1, 0.8])
    sim = Simulator(
        UavTeam.build(n, mass=4.0),
        Payload(mL, drag=8.0),
        Cables.build(lengths),
        uav_positions=uavs,
        payload_position=start,
    )
    state = Holder(sim, uavs).run(60.0)
    np.testing.assert_allclose(state.uav_pos, uavs, atol=1e-9)
    np.testing.assert_allclose(state.payload_pos, reference, atol=1e-6)
    assert np.linalg.norm(state.payload_vel) < 1e-9
    directions = state.uav_pos - state.payload_pos
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    weight = np.array([0.0, 0.0, mL * GRAVITY_M_S2])
    # cables at their length (geometry alone) may pull; the rest are slack and carry nothing
    at_length = np.abs(np.linalg.norm(uavs - reference, axis=1) - lengths) < 1e-7
    assert 1 <= at_length.sum() <= 3
    magnitudes = np.zeros(n)
    magnitudes[at_length], residual = nnls(directions[at_length].T, weight)
    assert residual < 1e-9 * weight[2]
    sim_magnitudes = state.tension_magnitude
    np.testing.assert_allclose(sim_magnitudes, magnitudes, rtol=0, atol=1e-9 * weight[2])
    # the tension vectors point along the cables, from payload to UAV
    np.testing.assert_allclose(
        state.tension, sim_magnitudes[:, None] * directions, atol=1e-9 * weight[2]
    )
    if n == 3:
        assert np.all(state.taut)
    assert np.all(sim_magnitudes[~state.taut] == 0.0)


def test_default_start_hangs_the_payload_at_rest():
    uavs = ring(4, 2.0, 5.0)
    lengths = np.array([3.0, 3.2, 3.1, 3.3])
    sim = Simulator(UavTeam.build(4), Payload(2.0), Cables.build(lengths), uav_positions=uavs)
    np.testing.assert_allclose(
        sim.state.payload_pos, lowest_point_reference(uavs, lengths), atol=1e-6
    )


def test_hover_thrust_carries_each_uavs_share_of_the_payload():
    # n UAVs on a ring over the payload: by symmetry each cable carries m_p g / n vertically.
    from tetherlift.cli.bench import held_ring

    for n in (3, 7):
        sim, _, _ = held_ring(n, payload_mass_kg=6.0)
        thrust = sim.hover_thrust()
        assert np.allclose(thrust, sim.team.weight + 6.0 * GRAVITY_M_S2 / n, rtol=1e-12)


def test_hover_thrust_leaves_a_slack_cable_out_and_sums_to_the_system_weight():
    sim = Simulator(
        UavTeam.build(4, mass=2.0),
        Payload(3.0),
        Cables.build([5.0, 5.0, 5.0, 9.0]),  # the fourth cable hangs slack
        uav_positions=[*ring(3, 3.0, 4.0), [0.5, 0.5, 4]],  # three cables exactly taut
        payload_position=[0, 0, 0],
    )
    thrust = sim.hover_thrust()
    assert thrust[3] == sim.team.weight[3]
    assert np.isclose(thrust.sum(), sim.team.weight.sum() + 3.0 * GRAVITY_M_S2, rtol=1e-12)

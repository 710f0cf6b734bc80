"""A rigid-body payload: statics against an independent KKT solution, energy and momentum
where they are conserved, the point mass as its limit, and the floor."""

import numpy as np
import pytest
from scipy.optimize import minimize, nnls, root
from scipy.spatial.transform import Rotation

from tetherlift.errors import ConfigError
from tetherlift.sim import GRAVITY_M_S2, Cables, Ground, Payload, RigidPayload, Simulator, UavTeam

# a beam 2 m long held at its four top corners by four UAVs above it
ATTACH = np.array([[0.9, 0.08, 0.05], [-0.9, 0.08, 0.05], [-0.9, -0.08, 0.05], [0.9, -0.08, 0.05]])
SIZE = (2.0, 0.2, 0.1)
UAVS = np.array([[1.3, 0.6, 3.0], [-1.1, 0.5, 3.2], [-1.2, -0.6, 3.0], [1.0, -0.4, 2.9]])
LENGTHS = np.array([2.0, 2.1, 1.9, 2.0])
MASS = 2.0


def beam(**kwargs):
    return RigidPayload(MASS, ATTACH, SIZE, **kwargs)


def held(body, **kwargs):
    """The beam under four UAVs held still (kinematic: their cables do no work)."""
    team = UavTeam.build(4, mass=1.0)
    return Simulator(team, body, Cables.build(LENGTHS), UAVS, kinematic=[True] * 4, **kwargs)


def _partial(f, x, k, h=1e-6):
    """d f / d x_k by a fourth-order central difference."""
    e = np.zeros_like(x)
    e[k] = h
    return (8 * (f(x + e) - f(x - e)) - (f(x + 2 * e) - f(x - 2 * e))) / (12 * h)


def kkt_pose():
    """The hanging pose as an optimisation, independent of the simulator: the lowest centre of
    mass (x = centre, rotation vector) with every anchor within its cable's length of its UAV;
    then the tensions of the taut cables from the six balance equations."""

    def anchors(x):
        return x[:3] + Rotation.from_rotvec(x[3:]).apply(ATTACH)

    def reach(x):  # >= 0: every cable long enough (m^2)
        return LENGTHS**2 - np.sum((UAVS - anchors(x)) ** 2, axis=1)

    start = np.r_[UAVS.mean(axis=0) - [0, 0, 1.8], 0, 0, 0]
    found = minimize(
        lambda x: x[2],
        start,
        method="SLSQP",
        constraints={"type": "ineq", "fun": reach},
        options={"ftol": 1e-15, "maxiter": 500},
    )
    taut = np.abs(reach(found.x)) < 1e-6

    # polish on the KKT conditions of the taut set: grad z = sum mu_i grad c_i, c_i = 0
    def kkt(y):
        x, mu = y[:6], y[6:]
        grad = np.array([_partial(lambda v: reach(v)[taut], x, k) for k in range(6)])
        return np.r_[np.eye(6)[2] + grad @ mu, reach(x)[taut]]

    solution = root(kkt, np.r_[found.x, found.multipliers[taut]], tol=1e-14)
    assert solution.success and np.abs(kkt(solution.x)).max() < 1e-10
    x = solution.x[:6]
    span = UAVS - anchors(x)
    q = span[taut] / np.linalg.norm(span[taut], axis=1)[:, None]
    arms = anchors(x)[taut] - x[:3]
    rows = np.vstack([q.T, np.cross(arms, q).T])  # force and torque of a unit tension
    weight = np.r_[0.0, 0.0, MASS * GRAVITY_M_S2, 0.0, 0.0, 0.0]
    tension = np.zeros(4)
    tension[taut], residual = nnls(rows, weight)
    assert residual < 1e-9
    return x, anchors(x), tension


def test_the_hanging_beam_settles_at_the_kkt_pose_with_its_tensions():
    """From level it settles (damped) where the KKT solution hangs it; left to itself the
    simulator starts it there, at rest."""
    x, anchors, tension = kkt_pose()
    at_rest = held(beam())
    np.testing.assert_allclose(at_rest.state.payload_pos, x[:3], atol=1e-6)
    np.testing.assert_allclose(at_rest.state.cable_anchor, anchors, atol=1e-6)
    sim = held(beam(drag=3.0, angular_drag=1.0), payload_euler=[0.0, 0.0, 0.0])
    state = sim.advance(60_000, np.zeros(4))
    assert np.abs(state.payload_vel).max() < 1e-7 and np.abs(state.payload_omega).max() < 1e-7
    np.testing.assert_allclose(state.payload_pos, x[:3], atol=1e-6)
    np.testing.assert_allclose(state.cable_anchor, anchors, atol=1e-6)
    np.testing.assert_allclose(state.tension_magnitude, tension, atol=1e-4)
    assert Rotation.from_quat(state.payload_quat, scalar_first=True).magnitude() > 0.05  # tilted


def tangent_motion(x):
    """A velocity and body rates of the beam at the pose ``x`` that stretch no cable (in
    the null space of the cables' Jacobian), scaled to 5 mm/s at the centre."""
    rotation = Rotation.from_rotvec(x[3:])
    arms = rotation.apply(ATTACH)
    span = UAVS - (x[:3] + arms)
    q = span / np.linalg.norm(span, axis=1)[:, None]
    rows = np.hstack([q, np.cross(arms, q)])  # d(stretch) = -rows . (v, omega_world)
    free = np.linalg.svd(rows)[2][-1]
    free *= 0.005 / np.linalg.norm(free[:3])
    return free[:3], rotation.inv().apply(free[3:])


def test_energy_is_conserved_while_the_beam_swings_on_taut_cables():
    """Held UAVs do no work and nothing drags: kinetic (turning included) plus potential
    energy stays, while the beam swings and turns on four taut cables (from a motion that
    stretches none: one that did would lose its stretching part in an inelastic impulse)."""
    x, _, _ = kkt_pose()
    velocity, rates = tangent_motion(x)
    sim = held(
        beam(),
        payload_position=x[:3],
        payload_euler=Rotation.from_rotvec(x[3:]).as_euler("ZYX")[::-1],
        payload_velocity=velocity,
        payload_omega=rates,
    )

    def energy(s):
        turning = 0.5 * s.payload_omega @ sim.payload.inertia @ s.payload_omega
        moving = 0.5 * MASS * s.payload_vel @ s.payload_vel
        return moving + turning + MASS * GRAVITY_M_S2 * s.payload_pos[2]

    first = energy(sim.state)
    spread, turned = 0.0, 0.0
    for _ in range(50):
        state = sim.advance(100, np.zeros(4))
        assert state.taut.all() and state.impulse.max() < 1e-9
        spread = max(spread, abs(energy(state) - first))
        turned = max(turned, np.abs(state.payload_omega).max())
    assert turned > 1e-3  # it really swung and turned
    assert spread < 1e-10 * MASS * GRAVITY_M_S2  # joules: an 0.1 nm height change


def momenta(sim, s):
    """The system's linear momentum and its angular momentum about the origin (the UAVs'
    spin apart: cables hold them at their centres and do not turn them)."""
    m = sim.team.mass
    linear = (m[:, None] * s.uav_vel).sum(0) + MASS * s.payload_vel
    spin = s.payload_rotation @ sim.payload.inertia @ s.payload_omega
    orbit = np.cross(s.uav_pos, m[:, None] * s.uav_vel).sum(0)
    return linear, orbit + np.cross(s.payload_pos, MASS * s.payload_vel) + spin


def test_momentum_of_the_spinning_team_in_free_fall():
    """No thrust: the team and the beam fall while they spin about the vertical, each UAV
    out along its taut, level cable from a corner of the beam. The UAVs' masses differ, so
    the cables pull the beam unevenly and it rocks and turns. The cables' forces are
    internal: linear momentum changes by gravity's impulse alone and angular momentum by
    gravity's moment alone."""
    masses = np.array([1.0, 1.6, 0.7, 1.3])
    centre = np.array([0.0, 0.0, 5.0])
    anchors = centre + ATTACH
    out = ATTACH[:, :2] / np.linalg.norm(ATTACH[:, :2], axis=1)[:, None]
    uavs = anchors + LENGTHS[:, None] * np.c_[out, np.zeros(4)]
    total = masses.sum() + MASS
    axis = (masses[:, None] * uavs).sum(0) / total + MASS * centre / total
    spin = np.array([0.0, 0.0, 1.2])
    team = UavTeam.build(4, mass=masses)
    sim = Simulator(
        team,
        beam(),
        Cables.build(LENGTHS),
        uavs,
        payload_position=centre,
        uav_velocities=np.cross(spin, uavs - axis),
        payload_velocity=np.cross(spin, centre - axis),
        payload_omega=spin,
    )
    p0, l0 = momenta(sim, sim.state)
    first_moment = (masses[:, None] * uavs).sum(0) + MASS * centre
    g = np.array([0.0, 0.0, -GRAVITY_M_S2])
    rates = []
    for _ in range(20):
        state = sim.advance(100, np.zeros(4))
        assert state.taut.all() and state.slack_to_taut == 0  # no impact
        rates.append(state.payload_omega.copy())
    t = state.time
    p1, l1 = momenta(sim, state)
    assert np.ptp(np.array(rates), axis=0).max() > 0.01  # the beam's rates change
    np.testing.assert_allclose(p1, p0 + total * g * t, rtol=0, atol=1e-9 * total)
    # gravity's moment about the origin integrates exactly: sum m r = first moment + P0 t
    # + M g t^2 / 2, whose last term is parallel to g
    moment = first_moment * t + p0 * t**2 / 2.0
    # (the position projection moves bodies by the step's length drift: 1e-7 of it here)
    np.testing.assert_allclose(l1, l0 + np.cross(moment, g), rtol=0, atol=1e-6 * np.abs(l0).max())


def test_linear_momentum_through_slack_to_taut_impacts():
    """Random velocities: cables go slack and snap taut; the impacts are internal."""
    rng = np.random.default_rng(4)
    sim = Simulator(
        UavTeam.build(4, mass=1.0),
        beam(),
        Cables.build(LENGTHS),
        UAVS,
        uav_velocities=rng.normal(scale=1.5, size=(4, 3)),
        payload_omega=[0.5, -1.0, 2.0],
    )
    p0, _ = momenta(sim, sim.state)
    state = sim.advance(2000, np.zeros(4))
    p1, _ = momenta(sim, state)
    assert state.slack_to_taut >= 3
    g = np.array([0.0, 0.0, -GRAVITY_M_S2])
    np.testing.assert_allclose(p1, p0 + 6.0 * g * state.time, rtol=0, atol=1e-9 * 6.0)


def test_a_body_whose_cables_meet_at_its_centre_moves_as_the_point_mass():
    """All attachments at the centre of mass: the cables cannot turn it, and its centre
    follows the point mass's trajectory."""
    uavs = np.array([[2.0, 0.0, 4.0], [-1.0, 1.7, 4.2], [-1.0, -1.7, 3.9]])
    lengths = np.array([3.0, 3.1, 2.9])
    team = UavTeam.build(3, mass=1.5)
    point = Simulator(team, Payload(MASS), Cables.build(lengths), uavs)
    body = RigidPayload(MASS, np.zeros((3, 3)), SIZE)
    rigid = Simulator(team, body, Cables.build(lengths), uavs, payload_omega=[0.0, 0.0, 0.3])
    thrust = point.hover_thrust() * 1.02
    np.testing.assert_allclose(rigid.hover_thrust(), point.hover_thrust(), rtol=1e-12)
    for _ in range(10):
        a = point.advance(200, thrust)
        b = rigid.advance(200, thrust)
        np.testing.assert_allclose(b.payload_pos, a.payload_pos, atol=1e-9)
        np.testing.assert_allclose(b.tension, a.tension, atol=1e-7)
    assert b.payload_omega[2] == pytest.approx(0.3, abs=1e-12)  # it turns on, untouched


def test_the_beam_rests_on_the_floor_and_lifts_off_level_when_pulled_up():
    """On the floor it rests on its corners (sinking a fraction of a millimetre); UAVs held
    above its attachments and climbing lift it off, still level."""
    above = np.c_[ATTACH[:, :2] * 1.05, np.full(4, 1.5)]
    sim = Simulator(
        UavTeam.build(4, mass=1.0),
        beam(),
        Cables.build([1.6] * 4),
        above,
        payload_position=[0.0, 0.0, 0.05],
        ground=Ground(0.0, 0.6),
        kinematic=[True] * 4,
    )
    rest = sim.advance(2000, np.zeros(4))
    assert 0.05 - 3e-4 < rest.payload_pos[2] < 0.05
    assert np.abs(rest.payload_vel).max() < 1e-4
    assert rest.tension_magnitude.max() == 0.0  # slack: the floor carries it
    climb = np.zeros((4, 3))
    climb[:, 2] = 1.0  # m/s^2 for 1 s, then on at 1 m/s
    sim.advance(1000, np.zeros(4), uav_accel=climb)
    state = sim.advance(1000, np.zeros(4))
    lowest = state.payload_pos[2] + (state.payload_rotation @ sim.payload.corners.T)[2].min()
    assert lowest > 0.2  # off the floor
    assert np.all(state.tension_magnitude > 0.0)
    tilt = np.degrees(np.arccos(state.payload_rotation[2, 2]))
    assert tilt < 1.0


def test_bad_bodies_are_refused_with_the_field():
    with pytest.raises(ConfigError, match=r"payload\.attachments"):
        held(RigidPayload(MASS, ATTACH[:3], SIZE))
    with pytest.raises(ConfigError, match=r"payload\.inertia"):
        RigidPayload(MASS, ATTACH, SIZE, inertia=[1.0, 1.0, 3.0])  # no such body
    with pytest.raises(ConfigError, match=r"payload\.inertia"):
        RigidPayload(MASS, ATTACH, SIZE, inertia=[[1.0, 0.5, 0], [0.0, 1.0, 0], [0, 0, 1.0]])
    with pytest.raises(ConfigError, match=r"payload\.size"):
        RigidPayload(MASS, ATTACH, (2.0, 0.0, 0.1))
    with pytest.raises(ConfigError, match="payload_euler"):
        point = Payload(1.0)
        Simulator(UavTeam.build(4), point, Cables.build(LENGTHS), UAVS, payload_euler=[0, 0, 1])

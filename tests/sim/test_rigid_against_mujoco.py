"""The rigid payload against MuJoCo: a free body with a site at each attachment point, held
by spatial tendons whose length limit is each cable (MuJoCo's soft unilateral constraint),
from sites where the UAVs are held still. MuJoCo's constraint gives as its time constant
shrinks: our inextensible cables are its limit."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tests.sim.test_rigid_payload import ATTACH, LENGTHS, MASS, UAVS, beam, held, tangent_motion
from tetherlift.sim import GRAVITY_M_S2

mujoco = pytest.importorskip("mujoco")


def _xyz(values) -> str:
    return " ".join(map(str, values))


def mujoco_beam(body, start, quat, timeconst, damping=0.0, dt=1e-4):
    """The beam of ``body`` (a RigidPayload) at ``start`` (3,) m and attitude ``quat``
    (w, x, y, z) under the four held UAVs, its cables' limits of time constant
    ``timeconst`` s, RK4 at ``dt`` s, and ``damping`` on its six velocities."""
    sites = "".join(
        f'<site name="u{i}" pos="{" ".join(map(str, p))}"/>' for i, p in enumerate(UAVS)
    )
    ends = "".join(
        f'<site name="a{i}" pos="{" ".join(map(str, s))}"/>' for i, s in enumerate(ATTACH)
    )
    tendons = "".join(
        f'<spatial limited="true" range="0 {length}" solreflimit="{timeconst} 1">'
        f'<site site="u{i}"/><site site="a{i}"/></spatial>'
        for i, length in enumerate(LENGTHS)
    )
    moments = " ".join(map(str, np.diag(body.inertia)))
    xml = f"""
    <mujoco>
      <option timestep="{dt}" integrator="RK4" gravity="0 0 {-GRAVITY_M_S2}"/>
      <worldbody>
        {sites}
        <body name="beam" pos="{" ".join(map(str, start))}" quat="{" ".join(map(str, quat))}">
          <joint type="free" damping="{damping}"/>
          <inertial pos="0 0 0" mass="{MASS}" diaginertia="{moments}"/>
          {ends}
        </body>
      </worldbody>
      <tendon>{tendons}</tendon>
    </mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    return model, mujoco.MjData(model)


def anchors_of(data):
    """The beam's attachment sites, world frame (4, 3) m."""
    return np.array([data.site(f"a{i}").xpos for i in range(4)])


def test_statics_match_stiff_mujoco_to_a_tenth_of_a_millimetre():
    """Both settle from the same level start, damped alike (drag on the centre's velocity
    and on the body rates), to the same hanging pose."""
    ours = held(beam(drag=3.0, angular_drag=3.0), payload_euler=[0.0, 0.0, 0.0])
    start = ours.state.payload_pos
    model, data = mujoco_beam(beam(), start, (1.0, 0.0, 0.0, 0.0), timeconst=0.002, damping=3.0)
    mujoco.mj_step(model, data, nstep=300_000)  # 30 s
    state = ours.advance(30_000, np.zeros(4))
    assert np.abs(data.qvel).max() < 1e-6 and np.abs(state.payload_vel).max() < 1e-6
    np.testing.assert_allclose(state.payload_pos, data.qpos[:3], atol=1e-4)
    np.testing.assert_allclose(state.cable_anchor, anchors_of(data), atol=1e-4)
    assert np.linalg.norm(state.payload_pos - start) > 0.01  # it moved to get there


def test_a_pushed_swing_stays_with_mujoco_and_closes_in_as_mujoco_stiffens():
    """From the hanging pose, a push that stretches no cable (MuJoCo's soft limit and our
    impulse would treat a stretching one differently): 5 s of swinging and turning."""
    ours = held(beam())
    rest = ours.state

    x = np.r_[
        rest.payload_pos, Rotation.from_quat(rest.payload_quat, scalar_first=True).as_rotvec()
    ]
    velocity, rates = tangent_motion(x)
    velocity, rates = 4.0 * velocity, 4.0 * rates  # 2 cm/s at the centre
    euler = Rotation.from_rotvec(x[3:]).as_euler("ZYX")[::-1]
    ours = held(
        beam(),
        payload_position=x[:3],
        payload_euler=euler,
        payload_velocity=velocity,
        payload_omega=rates,
    )
    track = []
    for _ in range(50):
        track.append(ours.advance(100, np.zeros(4)).cable_anchor)
    assert ours.state.taut.all()
    errors = []
    for timeconst in (0.02, 0.005, 0.002):
        model, data = mujoco_beam(beam(), x[:3], rest.payload_quat, timeconst)
        data.qvel[:3], data.qvel[3:] = velocity, rates
        worst = 0.0
        for k in range(50):
            mujoco.mj_step(model, data, nstep=1000)  # 0.1 s
            worst = max(worst, float(np.abs(anchors_of(data) - track[k]).max()))
        errors.append(worst)
    swing = np.ptp(np.array(track)[:, :, :2], axis=0).max()
    assert swing > 0.01  # it swung by centimetres
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.01

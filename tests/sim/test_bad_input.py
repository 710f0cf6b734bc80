"""Every bad input gives one clear error that names the parameter."""

import numpy as np
import pytest

from tests.conftest import PAPER_CABLES, PAPER_UAVS
from tetherlift import ConfigError, SimulationDiverged
from tetherlift.sim import Cables, Cylinder, Ground, Payload, Simulator, UavTeam


def build(**over):
    args = dict(
        team=UavTeam.build(4, mass=4.0),
        payload=Payload(6.0),
        cables=Cables.build(PAPER_CABLES),
        uav_positions=PAPER_UAVS,
        payload_position=[0.0, 0.0, 0.0],
    )
    args.update(over)
    return Simulator(**args)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: UavTeam.build(4, mass=[4, 4, -1, 4]), r"uav\.mass\[2\]: must be > 0"),
        (lambda: UavTeam.build(4, mass=0.0), r"uav\.mass\[0\]: must be > 0"),
        (lambda: UavTeam.build(2), r"uav count: must be an integer >= 3"),
        (
            lambda: UavTeam.build(4, inertia=[0.1, np.nan, 0.1]),
            r"uav\.inertia\[0, 1\]: must be finite",
        ),
        (lambda: UavTeam.build(4, body_radius=-0.2), r"uav\.body_radius\[0\]: must be > 0"),
        (lambda: UavTeam.build(4, mass=[4, 4, 4]), r"uav\.mass: expected shape \(4,\)"),
        (lambda: Payload(0.0), r"payload\.mass: must be > 0"),
        (lambda: Payload(float("nan")), r"payload\.mass: must be finite"),
        (lambda: Cables.build([7.68, 0.0, 9.84]), r"cables\.lengths\[1\]: must be > 0"),
        (lambda: Cables.build([1.0, 1.0, 1.0], model="rubber"), r"cables\.model: expected"),
        (lambda: Cylinder.build([0, 0], radius=-1.0), r"obstacle\.radius: must be > 0"),
        (lambda: build(cables=Cables.build(PAPER_CABLES[:3])), r"3 cables for 4 UAVs"),
        (
            lambda: build(payload_position=[0.0, 0.0, -0.5]),
            r"^cables\.lengths\[1\]: cable 2 is 7\.55 m long but UAV 2 \(uav_positions\[1\]\) "
            r"starts 7\.8899 m from the payload \(over by",
        ),
        (
            lambda: build(uav_positions=np.where(PAPER_UAVS == 5.0, np.nan, PAPER_UAVS)),
            r"uav_positions\[0, 0\]: must be finite",
        ),
        (
            lambda: build(ground=Ground(1.0)),
            r"payload_position\[0\]: z = .* m is below the ground at 1.0 m",
        ),
        (
            lambda: build(
                uav_positions=np.vstack([[25.0, 3.0, 5.0], PAPER_UAVS[1:]]), payload_position=None
            ),
            r"uav_positions\[0\], uav_positions\[2\]: UAVs 1 and 3 start 32\.28 m apart, more "
            r"than cables 1 and 3 reach together \(17\.52 m\)",
        ),
        (  # three cables of 5.2 m from a triangle of 10 m sides: any two meet, all three not
            lambda: build(
                cables=Cables.build([5.2, 5.2, 5.2, 20.0]),
                payload_position=None,
                uav_positions=[
                    [10.0 / np.sqrt(3.0) * np.cos(a), 10.0 / np.sqrt(3.0) * np.sin(a), 5.0]
                    for a in (0.0, 2.0 * np.pi / 3.0, 4.0 * np.pi / 3.0)
                ]
                + [[0.0, 0.0, 5.0]],
            ),
            r"uav_positions, cables\.lengths: no payload position keeps every cable within",
        ),
        (lambda: build(dt=0.0), r"dt: must be in"),
        (lambda: build(attitude_model="quaternionish"), r"attitude_model: expected"),
    ],
)
def test_bad_parameters_raise_one_clear_error(make, message):
    with pytest.raises(ConfigError, match=message):
        make()


def test_rounded_paper_start_is_repaired_and_said():
    sim = build()
    assert len(sim.notices) == 1
    assert "cable 3 was over-stretched by" in sim.notices[0]
    r = np.linalg.norm(PAPER_UAVS - sim.state.payload_pos, axis=1)
    assert np.all(r <= np.asarray(PAPER_CABLES) + 1e-9)


def test_nan_input_names_the_argument():
    sim = build()
    with pytest.raises(ConfigError, match=r"thrust\[1\]: must be finite"):
        sim.step([40.0, np.nan, 40.0, 40.0])
    with pytest.raises(ConfigError, match=r"torque: expected shape \(4, 3\)"):
        sim.step(np.full(4, 40.0), np.zeros((3, 3)))


@pytest.mark.parametrize(
    ("name", "index"),
    [("thrust", (2,)), ("torque", (1, 2)), ("external_force", (3, 0)), ("payload_force", (1,))],
)
def test_a_nan_in_an_array_already_of_the_kernels_type_is_named_and_nothing_steps(name, index):
    """Such arrays are checked by the compiled step, not converted; the error is the same."""
    sim = build()
    inputs = {
        "thrust": np.full(4, 40.0),
        "torque": np.zeros((4, 3)),
        "external_force": np.zeros((4, 3)),
        "payload_force": np.zeros(3),
    }
    inputs[name][index] = np.nan
    where = ", ".join(map(str, index))
    with pytest.raises(ConfigError, match=rf"{name}\[{where}\]: must be finite"):
        sim.step(**inputs)
    assert sim.state.step == 0 and np.isfinite(sim.state.uav_pos).all()


def test_divergence_names_the_step_and_the_quantity():
    sim = build()
    with pytest.raises(SimulationDiverged, match=r"diverged at step 1 \(t = 0.001 s\): UAV "):
        sim.step(np.full(4, 40.0), None, np.full((4, 3), 1e308))

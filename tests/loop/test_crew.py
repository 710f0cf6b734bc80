"""A lost UAV flies clear in a straight line at the clearance's speed, unless its cable is
still tied: once its cable tension estimate reaches ``tied_n`` on the way, it stops where it
is and holds (it would lift its side of the payload)."""

import numpy as np

from tetherlift.contracts import make_estimate_arrays
from tetherlift.control.reference import hold_reference
from tetherlift.loop.crew import make_clearance, steer_clear

DT = 1e-3


def test_a_lost_uav_climbs_clear_unless_its_cable_pulls_on_the_way():
    start = np.array([[0.0, 0.0, 5.0], [2.0, 0.0, 5.0]])
    ref = hold_reference(start)
    cable = make_estimate_arrays(2)
    clearance = make_clearance(2, 4.0, DT, tied_n=np.array([3.0, 3.0]))
    clearance.going[:] = True
    clearance.point_m[:] = start + (0.0, 0.0, 2.0)
    for k in range(1000):  # 1 s: 4 m/s covers the 2 m climb
        if k * DT >= 0.25:  # UAV 1's cable tightens 1 m up: it was tied after all
            cable.tension[1] = (0.0, 0.0, 3.5)
        steer_clear(clearance, ref, cable)
    np.testing.assert_allclose(ref.pos[0], start[0] + (0.0, 0.0, 2.0))  # clear, holding
    assert np.all(ref.vel[0] == 0.0)
    stopped_m = ref.pos[1, 2] - start[1, 2]
    assert abs(stopped_m - 4.0 * 0.25) <= 4.0 * DT  # stopped where it felt the pull
    np.testing.assert_allclose(clearance.point_m[1], ref.pos[1])
    assert np.all(ref.vel[1] == 0.0)

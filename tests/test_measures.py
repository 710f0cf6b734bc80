"""The quantities written once (tetherlift.measures): the compiled twins agree with the
array forms the analysis uses."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from numba import njit

from tetherlift.measures import (
    crew_centroid_kernel,
    crew_mean,
    crew_spread_kernel,
    tension_spread,
)


@njit
def _spread(tension, crew):
    return crew_spread_kernel(tension, crew)


@njit
def _centroid(values, crew, out):
    crew_centroid_kernel(values, crew, out)


finite = st.floats(-50.0, 50.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(arrays(np.float64, (6, 3), elements=finite), st.sets(st.integers(0, 5), min_size=1))
def test_the_compiled_spread_and_centroid_are_the_array_forms_over_the_crew(tension, rows):
    crew = np.array(sorted(rows), dtype=np.int64)
    gamma = np.linalg.norm(tension, axis=1)
    assert np.isclose(_spread(tension, crew), tension_spread(gamma[crew]), rtol=1e-12, atol=0)
    out = np.zeros(3)
    _centroid(tension, crew, out)
    mask = np.isin(np.arange(6), crew)[None, :]
    np.testing.assert_allclose(out, crew_mean(mask, tension[None])[0], rtol=1e-12, atol=1e-12)


def test_a_cut_cable_and_a_lost_uav_are_left_out():
    gamma = np.array([10.0, 12.0, np.nan, 11.0])
    assert tension_spread(gamma) == (12.0 - 10.0) / 11.0
    tension = np.array([[0, 0, 10.0], [0, 0, 12.0], [0, 0, 0.0], [0, 0, 11.0]])
    assert _spread(tension, np.array([0, 1, 3])) == tension_spread(gamma)

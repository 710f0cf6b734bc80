from typing import NamedTuple

import numpy as np

from tetherlift.sim.random_stream import normal, stream_state, uniform


class Owner(NamedTuple):
    rng: np.ndarray
    spare_normal: np.ndarray


def owner(seed: int) -> Owner:
    return Owner(np.array([stream_state(seed)], dtype=np.uint64), np.zeros(2))


def test_a_stream_draws_uniform_and_normal_numbers_of_the_stated_spread():
    draws = 20_000
    stream = owner(7)
    u = np.array([uniform(stream) for _ in range(draws)])
    assert u.min() >= 0.0
    assert u.max() < 1.0
    assert abs(u.mean() - 0.5) < 4.0 * np.sqrt(1.0 / 12.0 / draws)
    x = np.array([normal(stream, 2.0) for _ in range(draws)])
    assert abs(x.mean()) < 4.0 * 2.0 / np.sqrt(draws)
    assert abs(x.std() - 2.0) < 0.04  # 2 % (the std's own spread is 0.5 % here)
    assert abs(np.mean(np.abs(x) > 2.0) - 0.3173) < 0.02  # beyond one sigma, as a normal


def test_the_same_seed_gives_the_same_numbers_and_zero_spread_draws_none():
    a, b, c = owner(3), owner(3), owner(4)
    first = [normal(a, 1.0) for _ in range(5)]
    assert first == [normal(b, 1.0) for _ in range(5)]
    assert first != [normal(c, 1.0) for _ in range(5)]
    state = (a.rng.copy(), a.spare_normal.copy())
    assert normal(a, 0.0) == 0.0
    assert a.rng[0] == state[0][0]
    assert np.array_equal(a.spare_normal, state[1])

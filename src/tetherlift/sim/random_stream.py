"""A seeded random stream of one's own, for kernels that draw many numbers a step.

Every kernel that draws (both kinds of sensor, the wind's gusts) draws from a stream of its
owner, never from numba's global generator: that one costs about 20 ns a call, and its state
is one per thread, shared by every simulator the thread steps, so two missions stepped in one
process (or on one thread of a batch) would draw each other's numbers. A stream here is
two small arrays of its owner (a named tuple with ``rng``, (1,) uint64, the xorshift64*
state, and ``spare_normal``, (2,), whether a second Box-Muller normal is kept and its
value): about 2 ns a uniform and 20 ns a normal, and each owner draws from its own stream,
so runs with the same seed are identical whatever else draws.

The draws themselves (:func:`_uniform`, :func:`_normal`) are kernels called on the stream's two
arrays, and only the one-line accessors taking the owner are inlined: inlined whole at
numba's IR level, the twenty-odd places that draw made the sensors' kernel take twice as long
to compile (9.8 s against 4.6, numba's compile events on a cold cache), and the loop runs
no slower for the calls (``tetherlift bench loop``).
"""

import math

import numpy as np

from tetherlift.jit import inline_kernel, kernel


def stream_state(seed: int) -> int:
    """A well-mixed, non-zero 64-bit state from any seed (SplitMix64's finaliser)."""
    z = (seed + 0x9E3779B97F4A7C15) % 2**64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) % 2**64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) % 2**64
    return (z ^ (z >> 31)) or 1


@kernel
def _uniform(rng):
    """A uniform number in [0, 1) from the xorshift64* state ``rng`` (1,) uint64."""
    x = rng[0]
    x ^= x >> np.uint64(12)
    x ^= x << np.uint64(25)
    x ^= x >> np.uint64(27)
    rng[0] = x
    return float((x * np.uint64(2685821657736338717)) >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@kernel
def _normal(rng, spare, std):
    """A normal number of standard deviation ``std`` (0: none drawn) by Box-Muller from
    ``rng``, the second of each pair kept in ``spare`` (2,) for the next call."""
    if std <= 0.0:
        return 0.0
    if spare[0] != 0.0:
        spare[0] = 0.0
        return std * spare[1]
    radius = math.sqrt(-2.0 * math.log(1.0 - _uniform(rng)))
    angle = 2.0 * math.pi * _uniform(rng)
    spare[0] = 1.0
    spare[1] = radius * math.sin(angle)
    return std * radius * math.cos(angle)


@inline_kernel
def uniform(owner):
    """A uniform number in [0, 1) from ``owner.rng`` (xorshift64*)."""
    return _uniform(owner.rng)


@inline_kernel
def normal(owner, std):
    """A normal number of standard deviation ``std`` (0: none drawn) from ``owner``'s stream
    (:func:`_normal`)."""
    return _normal(owner.rng, owner.spare_normal, std)


@inline_kernel
def shift_along(point, distance, x, y, z):
    """Move ``point`` (3,) by ``distance`` along ``(x, y, z)`` (any length; three normal
    draws give a uniformly random direction)."""
    norm = max(math.sqrt(x * x + y * y + z * z), 1e-12)
    point[0] += distance * x / norm
    point[1] += distance * y / norm
    point[2] += distance * z / norm

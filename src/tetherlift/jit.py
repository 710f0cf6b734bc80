"""The two decorators the compiled kernels use, and a warm-up for real-time callers.

``kernel`` is ``numba.njit(cache=True, _nrt=False)``: compiled once, cached on disk, and
without numba's reference-counting runtime. The kernels never allocate (scratch space comes
in a :class:`~tetherlift.sim.layout.Workspace`); with the runtime, every array in every tuple
argument is reference-counted on every inner call, which made a 4-UAV step five times slower
(``tetherlift bench sim`` shows the figures). A kernel that needs to allocate cannot compile
under this decorator: that is the point.

``inline_kernel`` is the same, inlined into its callers at numba's IR level. A call still
copies its tuple arguments: a planner step copied its 40-field params and 30-array state into
each helper it called, 0.1-0.3 us of a 0.9 us step; the small helpers called every step are
inlined instead.
"""

from numba import njit, typeof
from numba.core.registry import CPUDispatcher

kernel = njit(cache=True, _nrt=False)
inline_kernel = njit(cache=True, _nrt=False, inline="always")


def warm_up(function, *args) -> None:
    """Compile ``function`` for these arguments (or load it from the cache) without calling
    it, if numba compiles it: a real-time caller does this before its first deadline."""
    if isinstance(function, CPUDispatcher):
        function.compile(tuple(typeof(a) for a in args))

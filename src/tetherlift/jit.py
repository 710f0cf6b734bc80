"""The one decorator every compiled kernel uses.

``kernel`` is ``numba.njit(cache=True, _nrt=False)``: compiled once, cached on disk, and
without numba's reference-counting runtime. The kernels never allocate (scratch space comes
in a :class:`~tetherlift.sim.layout.Workspace`), and without the runtime a call that passes
the packed tuples of arrays costs nothing extra; with it, every array in every tuple argument
is reference-counted on every inner call, which made a 4-UAV step five times slower
(``tetherlift bench sim`` shows the figures). A kernel that needs to allocate cannot compile
under this decorator: that is the point.
"""

from numba import njit

kernel = njit(cache=True, _nrt=False)

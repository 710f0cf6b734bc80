"""Arguments bound once, so that calling compiled code often costs no argument unboxing.

Calling a compiled function from Python unboxes every array of every named-tuple argument:
the closed loop's ~200 arrays cost about 40 us per call, four times the ten control steps of
a learning environment's step, and the simulator's three tuples most of a Python
``Simulator.step()``. :func:`bind` packs a tuple of them once into a numba structref (a
single pointer crossing from Python); compiled code unpacks ``bound.args`` inside. The
arrays are shared, not copied: the Python side sees every change.
"""

from __future__ import annotations

from numba import njit, types
from numba.experimental import structref


@structref.register
class BoundType(types.StructRef):
    """The numba type of :class:`Bound`."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class Bound(structref.StructRefProxy):
    """A tuple of arguments, bound (see the module docstring); compiled code reads
    ``bound.args``."""


structref.define_proxy(Bound, BoundType, ["args"])


@njit(cache=True)
def bind(args) -> Bound:
    """Bind a tuple of arguments (named tuples of arrays, arrays, numbers)."""
    return Bound(args)

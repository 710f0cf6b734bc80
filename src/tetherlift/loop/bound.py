"""Loop arguments bound once, so that a short batch of steps costs no argument unboxing.

Calling a compiled function from Python unboxes every array of every named-tuple argument:
the closed loop's ~200 arrays cost about 40 us per call, four times the ten control steps of
a learning environment's step. :func:`bind` packs them once into a numba structref (a single
pointer crossing from Python); the generated ``run_bound`` of :mod:`tetherlift.loop.compiled`
unpacks them inside compiled code. The arrays are shared, not copied: the Python side sees
every change.
"""

from __future__ import annotations

from numba import njit, types
from numba.experimental import structref


@structref.register
class LoopArgsType(types.StructRef):
    """The numba type of :class:`LoopArgs`."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class LoopArgs(structref.StructRefProxy):
    """The closed loop's arguments, bound (see the module docstring)."""


structref.define_proxy(LoopArgs, LoopArgsType, ["args"])


@njit(cache=True)
def bind(args) -> LoopArgs:
    """Bind the tuple of ``run_steps``'s arguments but the last two (log_every, n_steps)."""
    return LoopArgs(args)

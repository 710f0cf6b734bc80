"""The flight stack: tension observer (15), position law (18), attitude law (20).

It reads an :class:`~tetherlift.observation.Observation` and a reference, and nothing about
the payload or the cables (this package never imports :mod:`tetherlift.sim`).
"""

from tetherlift.control.gains import (
    ConditionMargins,
    ControlGains,
    GainConditionError,
    check_gains,
    condition_margins,
)
from tetherlift.control.reference import ReferenceArrays, hold_reference
from tetherlift.control.stack import FlightStack

__all__ = [
    "ConditionMargins",
    "ControlGains",
    "FlightStack",
    "GainConditionError",
    "ReferenceArrays",
    "check_gains",
    "condition_margins",
    "hold_reference",
]

"""Input validation shared by every configuration type.

Each helper raises :class:`tetherlift.ConfigError` with one message that names the field, the
first offending index and the reason, e.g. ``uav.mass[2]: must be > 0, got -1.0``.
"""

import numpy as np

from tetherlift.errors import ConfigError


def _where(name: str, arr: np.ndarray, mask: np.ndarray) -> str | None:
    """``name[i, j]`` of the first True entry of ``mask`` (just ``name`` for a scalar)."""
    if arr.ndim == 0:
        return name if bool(mask) else None
    bad = np.argwhere(mask)
    if not bad.size:
        return None
    return f"{name}{[int(i) for i in bad[0]]}"


def _value(arr: np.ndarray, mask: np.ndarray):
    return arr[()] if arr.ndim == 0 else arr[tuple(np.argwhere(mask)[0])]


def as_array(name: str, value, shape: tuple[int, ...]) -> np.ndarray:
    """Broadcast ``value`` to a float array of ``shape``; reject non-numbers, NaN and infinity."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"{name}: expected numbers, got {value!r}") from None
    try:
        arr = np.broadcast_to(arr, shape).copy()
    except ValueError:
        raise ConfigError(
            f"{name}: expected shape {shape} (or one that broadcasts to it), got {arr.shape}"
        ) from None
    where = _where(name, arr, ~np.isfinite(arr))
    if where:
        raise ConfigError(f"{where}: must be finite, got {_value(arr, ~np.isfinite(arr))}")
    return arr


def require_positive(name: str, arr: np.ndarray) -> None:
    """Raise naming the first entry of ``arr`` that is not strictly positive."""
    where = _where(name, arr, arr <= 0.0)
    if where:
        raise ConfigError(f"{where}: must be > 0, got {_value(arr, arr <= 0.0)}")


def require_non_negative(name: str, arr: np.ndarray) -> None:
    """Raise naming the first entry of ``arr`` that is negative."""
    where = _where(name, arr, arr < 0.0)
    if where:
        raise ConfigError(f"{where}: must be >= 0, got {_value(arr, arr < 0.0)}")

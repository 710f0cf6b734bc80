"""What the 3D views of a run share (the Rerun replay and the MCAP scene): which logged
samples they draw, and the colour of a cable's tension."""

from __future__ import annotations

import numpy as np

from tetherlift.runlog import RunLog

SCENE_HZ = 30.0  # 3D frames per simulated second at most


def scene_rows(log: RunLog) -> np.ndarray:
    """The logged samples drawn in 3D: at most SCENE_HZ per second, the last one included."""
    if len(log.time) < 2:
        return np.arange(len(log.time))
    step = max(1, round(1.0 / (SCENE_HZ * float(log.time[1] - log.time[0]))))
    return np.unique(np.append(np.arange(0, len(log.time), step), len(log.time) - 1))


def tension_rgba(gamma, highest_N: float) -> np.ndarray:
    """(..., 4) RGBA in [0, 1] from tensions (N): blue slack to red at ``highest_N``."""
    f = np.clip(np.asarray(gamma, dtype=float) / max(highest_N, 1e-12), 0.0, 1.0)
    return np.stack([f, np.full_like(f, 0.2), 1.0 - f, np.ones_like(f)], axis=-1)

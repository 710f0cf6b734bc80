"""What the 3D views of a run share (the Rerun replay and the MCAP scene): which logged
samples they draw, and the colour of a cable's tension."""

from __future__ import annotations

import numpy as np

SCENE_HZ = 30.0  # 3D frames per simulated second at most


def scene_rows(time_s) -> np.ndarray:
    """The samples at ``time_s`` (s, increasing) drawn in 3D: at most about SCENE_HZ per
    second at their median spacing (a run's fixed step, a flight's setpoint period), the
    last one included."""
    time_s = np.asarray(time_s, dtype=float)
    if len(time_s) < 2:
        return np.arange(len(time_s))
    step = max(1, round(1.0 / (SCENE_HZ * float(np.median(np.diff(time_s))))))
    return np.unique(np.append(np.arange(0, len(time_s), step), len(time_s) - 1))


def tension_rgba(gamma, highest_N: float) -> np.ndarray:
    """(..., 4) RGBA in [0, 1] from tensions (N): blue slack to red at ``highest_N``."""
    f = np.clip(np.asarray(gamma, dtype=float) / max(highest_N, 1e-12), 0.0, 1.0)
    return np.stack([f, np.full_like(f, 0.2), 1.0 - f, np.ones_like(f)], axis=-1)

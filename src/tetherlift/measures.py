"""Quantities every runner and the analysis compute the same way, written once.

* :func:`tension_spread`: (max - min) / mean of tension magnitudes over the cables that count
  (a cut cable, NaN, is left out; a team that lost UAVs counts its crew's);
* :func:`tension_j1`: J1 of the paper, the squared deviations from the mean tension;
* :func:`crew_mean`: the mean over the UAVs still in the team (a centroid, its velocity);

each over arrays (the analysis of a log, the team's own view at the end of a flight), and
their compiled twins :func:`crew_spread_kernel` and :func:`crew_centroid_kernel` for the
learning environments' per-step readout (held to the array forms by
``tests/test_measures.py``).
"""

from __future__ import annotations

import math

import numpy as np

from tetherlift.jit import inline_kernel


def tension_spread(gamma: np.ndarray) -> np.ndarray:
    """(max - min) / mean over the last axis, the cables (NaN: a cut cable, left out)."""
    mean = np.nanmean(gamma, axis=-1)
    return (np.nanmax(gamma, axis=-1) - np.nanmin(gamma, axis=-1)) / np.maximum(mean, 1e-12)


def tension_j1(gamma: np.ndarray) -> np.ndarray:
    """J1 over the last axis, the cables (NaN: a cut cable, left out)."""
    return np.nansum((gamma - np.nanmean(gamma, axis=-1, keepdims=True)) ** 2, axis=-1)


def crew_mean(crew: np.ndarray, values: np.ndarray) -> np.ndarray:
    """(K, ...) the mean of ``values`` (K, n, ...) over the UAVs ``crew`` (K, n) bool marks
    at each sample (those not called lost)."""
    weights = crew / np.maximum(crew.sum(axis=1, keepdims=True), 1)
    return np.einsum("kn,kn...->k...", weights, values)


@inline_kernel
def crew_spread_kernel(tension, crew):
    """:func:`tension_spread` of the magnitudes of ``tension`` (n, 3) N over the rows
    ``crew`` (k,) int64."""
    low, high, mean = math.inf, 0.0, 0.0
    size = crew.shape[0]
    for r in range(size):
        t = tension[crew[r]]
        gamma = math.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2])
        low, high, mean = min(low, gamma), max(high, gamma), mean + gamma / size
    return (high - low) / max(mean, 1e-12)


@inline_kernel
def crew_centroid_kernel(values, crew, out):
    """``out`` (3,) = the mean of the rows ``crew`` (k,) int64 of ``values`` (n, 3): a
    centroid, or its velocity, as :func:`crew_mean` takes it."""
    size = crew.shape[0]
    for c in range(3):
        out[c] = 0.0
    for r in range(size):
        for c in range(3):
            out[c] += values[crew[r], c] / size

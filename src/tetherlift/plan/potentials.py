"""The potentials of the planning cost J2 in (3), each with its derivative.

The paper names V_ij, V_obs and V_tar without defining them. This package uses:

* **Repulsion** (the obstacle potential V_obs, and the inner wall of V_ij): on a clearance
  ``rho`` (m) with range of influence ``rho0`` (m) and gain ``k`` (m^3/s),

      V(rho) = k/2 (1/rho - 1/rho0)^2   for rho < rho0,   0 otherwise.

  V and its derivative vanish at ``rho0`` (the potential "activates" smoothly), and V grows
  without bound as rho -> 0 (contact). Below ``RHO_FLOOR_M`` it continues along its tangent:
  a body already in contact is pushed out with the (large) force it would feel at the floor.
* **Spacing band** V_ij on the distance d_ij (m) between two desired positions:
  repulsion on the clearance ``d - d_contact`` with range ``d_min - d_contact`` inside the band's
  lower edge ``d_min``, zero inside the band ``[d_min, d_max]``, and a spring
  ``k_spring/2 (h - d_max)^2`` (k_spring in 1/(m s)) on their horizontal distance h beyond its
  upper edge ``d_max``, plus a weak spring ``k_shape/2 (h - h_0)^2`` towards the pair's
  horizontal distance h_0 in the start formation, so that a formation squeezed through a gap
  opens up again instead of staying folded. The wall keeps bodies apart in 3D, while the
  springs leave UAVs free to climb or sink (which is how a slack cable's UAV takes up its share
  of the load).
* **Target** V_tar on the error e = p_c - p_t (m), a pseudo-Huber bowl with gain ``a`` (m/s)
  and knee ``delta`` (m):

      V(e) = a (sqrt(|e|^2 + delta^2) - delta),   |grad V| = a |e| / sqrt(|e|^2 + delta^2) < a.

  The pull is bounded by ``a`` far from the target (a bounded cruise speed, see
  :mod:`tetherlift.plan.planner`) and linear inside the knee, so the team slows smoothly.

J2 is in m^2/s: its negative gradient is the velocity (8) the admittance model tracks.
"""

from __future__ import annotations

import math

from tetherlift.jit import kernel

RHO_FLOOR_M = 1e-3


@kernel
def repulsion(rho, rho0, gain):
    """(V, dV/drho) of the repulsion on clearance ``rho`` (m): see the module docstring."""
    if rho >= rho0:
        return 0.0, 0.0
    r = max(rho, RHO_FLOOR_M)
    excess = 1.0 / r - 1.0 / rho0
    value = 0.5 * gain * excess * excess
    slope = -gain * excess / (r * r)
    if rho < RHO_FLOOR_M:  # continued along its tangent: finite, and still rising
        value += slope * (rho - RHO_FLOOR_M)
    return value, slope


@kernel
def spacing_band(d, flat, d_contact, d_min, d_max, rest, gain_repel, gain_spring, gain_shape):
    """(V, dV/dd, dV/dflat) of the spacing potential V_ij at the distance ``d`` (m) of two UAVs
    and their horizontal distance ``flat`` <= d (m): see the module docstring."""
    value = 0.0
    slope_d = 0.0
    if d < d_min:
        value, slope_d = repulsion(d - d_contact, d_min - d_contact, gain_repel)
    offset = flat - rest
    value += 0.5 * gain_shape * offset * offset
    slope_flat = gain_shape * offset
    if flat > d_max:
        stretch = flat - d_max
        value += 0.5 * gain_spring * stretch * stretch
        slope_flat += gain_spring * stretch
    return value, slope_d, slope_flat


@kernel
def target_bowl(distance, gain, knee):
    """(V, dV/d|e|) of the target potential V_tar at ``distance`` = |e| (m) from the target."""
    root = math.sqrt(distance * distance + knee * knee)
    return gain * (root - knee), gain * distance / root

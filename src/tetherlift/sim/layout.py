"""The packed arrays the compiled kernels work on.

Three named tuples of arrays, each field documented with its shape, unit and frame:

* :class:`ModelArrays`: the fixed physical model (read only in the kernels);
* :class:`StateArrays`: the true state, advanced in place by one step;
* :class:`Workspace`: scratch space, so that a step allocates nothing.

All vectors are in the inertial world frame (z up) unless a field says otherwise.
"""

import math
from typing import NamedTuple

import numpy as np


class ModelArrays(NamedTuple):
    """Physical model: n UAVs, n cables, one payload, m cylinders, an optional floor."""

    dt: float  # s, the fixed step
    substeps: int  # RK4 sub-steps per step (more than one for stiff elastic cables)
    gravity: float  # m/s^2, magnitude; the gravity vector is (0, 0, -gravity)
    attitude_model: int  # 0 = Euler (paper), 1 = SO(3)
    uav_mass: np.ndarray  # (n,) kg
    uav_inv_mass: np.ndarray  # (n,) 1/kg, 0 for a kinematic UAV (it follows ws.accel_held)
    uav_inertia: np.ndarray  # (n, 3) kg m^2, principal moments (Ix, Iy, Iz), body frame
    body_radius: np.ndarray  # (n,) m
    thrust_min: np.ndarray  # (n,) N
    thrust_max: np.ndarray  # (n,) N
    torque_max: np.ndarray  # (n, 3) N m, body frame
    payload_mass: float  # kg
    payload_drag: float  # N s/m, linear air drag on the payload
    payload_rigid: bool  # a rigid body (6 DOF), or a point mass (3 DOF: the rest unused)
    payload_inertia: np.ndarray  # (3, 3) kg m^2, about the centre of mass, body frame
    payload_inv_inertia: np.ndarray  # (3, 3) 1/(kg m^2), its inverse
    payload_angular_drag: float  # N m s/rad, air drag on the body's turning (-drag omega)
    payload_attach: np.ndarray  # (n, 3) m, cable i's attachment point, body frame (0: point)
    payload_corners: np.ndarray  # (c, 3) m, the body's floor contact points, body frame
    contact_stiffness: float  # N/m, a rigid body's floor contact per corner (penalty)
    contact_damping: float  # N s/m, its damping per corner
    cable_model: int  # 0 = inextensible, 1 = elastic
    cable_length: np.ndarray  # (n,) m
    cable_stiffness: np.ndarray  # (n,) N/m (elastic model)
    cable_damping: np.ndarray  # (n,) N s/m (elastic model)
    capture_gap_m: float  # m, a cable within this of its length may carry tension
    stabilization_rate: float  # 1/s, Baumgarte rate of the unilateral cable constraints
    ground_enabled: bool
    ground_height: float  # m, z of the floor
    ground_friction: float  # Coulomb coefficient of the floor
    obstacle_radius: np.ndarray  # (m,) m
    obstacle_wp_start: np.ndarray  # (m + 1,) int64, obstacle k owns [start[k], start[k + 1])
    obstacle_wp_time: np.ndarray  # (K,) s
    obstacle_wp_xy: np.ndarray  # (K, 2) m
    obstacle_velocity: np.ndarray  # (m, 2) m/s, drift after the last waypoint
    uav_lost_time: np.ndarray  # (n,) s, when UAV i's rotors stop (inf: never)
    cable_cut_time: np.ndarray  # (n,) s, when cable i snaps or is released (inf: never)
    wind_mean: np.ndarray  # (3,) m/s, the mean wind
    gust_sigma: np.ndarray  # (3,) m/s, the gusts' standard deviation per axis
    gust_time: float  # s, the gusts' correlation time (first-order Dryden form; 0: no gusts)
    uav_drag: np.ndarray  # (n,) N s/m, linear air drag of each UAV (relative to the wind)


class StateArrays(NamedTuple):
    """True state of the coupled system, plus what the last step applied and detected."""

    time: np.ndarray  # (1,) s
    step: np.ndarray  # (1,) int64, steps taken
    uav_pos: np.ndarray  # (n, 3) m
    uav_vel: np.ndarray  # (n, 3) m/s
    euler: np.ndarray  # (n, 3) rad, ZYX Euler angles (roll, pitch, yaw)
    euler_rate: np.ndarray  # (n, 3) rad/s
    quat: np.ndarray  # (n, 4) unit quaternion (w, x, y, z), body to world
    body_rate: np.ndarray  # (n, 3) rad/s, body frame
    rotation: np.ndarray  # (n, 3, 3) body to world
    payload_pos: np.ndarray  # (3,) m, the centre of mass
    payload_vel: np.ndarray  # (3,) m/s
    payload_quat: np.ndarray  # (4,) unit quaternion (w, x, y, z), body to world (rigid body)
    payload_omega: np.ndarray  # (3,) rad/s, angular velocity, body frame (rigid body)
    payload_rotation: np.ndarray  # (3, 3) body to world (rigid body; identity otherwise)
    cable_anchor: np.ndarray  # (n, 3) m, where cable i holds the payload (its attachment)
    tension: np.ndarray  # (n, 3) N, T_i from the payload towards UAV i (pulls UAV i by -T_i)
    taut: np.ndarray  # (n,) bool
    impulse: np.ndarray  # (n,) N s, cable impulse applied at the end of the last step
    slack_to_taut: np.ndarray  # (1,) int64, cumulative count of slack-to-taut impacts
    uav_on_ground: np.ndarray  # (n,) bool
    payload_contact: np.ndarray  # (1,) int64: 0 airborne, 1 sliding, 2 sticking on the floor
    thrust_applied: np.ndarray  # (n,) N, after saturation
    torque_applied: np.ndarray  # (n, 3) N m, body frame, after saturation
    obstacle_center: np.ndarray  # (m, 2) m
    uav_clearance: np.ndarray  # (n, m) m, UAV body sphere to cylinder surface
    cable_hits: np.ndarray  # (n, m) bool, cable segment i passes through cylinder k
    payload_hits: np.ndarray  # (m,) bool, payload inside cylinder k
    wind: np.ndarray  # (3,) m/s, the wind now (mean plus gust)
    cable_cut: np.ndarray  # (n,) bool, cable i has snapped or been released
    rng: np.ndarray  # (1,) uint64, the gusts' own random stream (tetherlift.sim.random_stream)
    spare_normal: np.ndarray  # (2,) that stream's kept Box-Muller normal


class Workspace(NamedTuple):
    """Scratch arrays for one step (no allocation in the hot loop)."""

    att_y: np.ndarray  # (n, 7)
    att_k: np.ndarray  # (4, n, 7)
    att_tmp: np.ndarray  # (n, 7)
    thrust_dir: np.ndarray  # (4, n, 3)
    pos0: np.ndarray  # (n, 3)
    vel0: np.ndarray  # (n, 3)
    spos: np.ndarray  # (n, 3)
    svel: np.ndarray  # (n, 3)
    kpos: np.ndarray  # (4, n, 3)
    kvel: np.ndarray  # (4, n, 3)
    pl0: np.ndarray  # (2, 3) payload position and velocity at the step start
    spl: np.ndarray  # (2, 3) payload stage position and velocity
    kpl: np.ndarray  # (4, 2, 3)
    force: np.ndarray  # (n, 3) N, non-cable force on each UAV
    payload_force: np.ndarray  # (3,) N, non-cable force on the payload held over the step
    stage_payload_force: np.ndarray  # (3,) N, the same plus drag at an RK4 stage
    WL: np.ndarray  # (6, 6) payload inverse mass (contact mode) and inertia (rigid body)
    q: np.ndarray  # (n, 3) unit vectors, cable anchor to UAV
    J: np.ndarray  # (n, 6) the payload's Jacobian rows of the cables (cable_geometry)
    apos: np.ndarray  # (n, 3) m, the cables' anchors at the current stage
    avel: np.ndarray  # (n, 3) m/s, their velocities
    rho: np.ndarray  # (n, 3) m, their world-frame arms from the centre of mass
    afree: np.ndarray  # (6,) the payload's acceleration without cable tension (world frame)
    prot0: np.ndarray  # (7,) the payload's quaternion and body rates at the step start
    sprot: np.ndarray  # (7,) the same at an RK4 stage
    kprot: np.ndarray  # (4, 7) their derivatives at the stages
    srot: np.ndarray  # (3, 3) the payload's rotation at the current stage
    pquat: np.ndarray  # (1, 4) a quaternion being turned (projections)
    r: np.ndarray  # (n,)
    rdot: np.ndarray  # (n,)
    comp: np.ndarray  # (n,) 1/kg
    rhs: np.ndarray  # (n,)
    lam: np.ndarray  # (n,)
    lam_avg: np.ndarray  # (n,)
    slack: np.ndarray  # (n,)
    cand: np.ndarray  # (n,) bool
    active: np.ndarray  # (n,) bool
    G: np.ndarray  # (6, 7) a k x k system and its right-hand side
    z: np.ndarray  # (2, 6)
    dense: np.ndarray  # (n, n + 1)
    index: np.ndarray  # (n,) int64
    taut_prev: np.ndarray  # (n,) bool, cable taut at the end of the previous sub-step
    lam_step: np.ndarray  # (n,) N, mean tension magnitude over the step's sub-steps
    force_held: np.ndarray  # (n, 3) N, the extra force plus the wind's drag, held over a step
    payload_push: np.ndarray  # (3,) N, an external force on the payload, held over a step
    accel_held: np.ndarray  # (n, 3) m/s^2, the acceleration of each kinematic UAV (else 0)


def make_workspace(n: int) -> Workspace:
    """Allocate scratch space for n UAVs."""
    f = np.zeros
    return Workspace(
        att_y=f((n, 7)),
        att_k=f((4, n, 7)),
        att_tmp=f((n, 7)),
        thrust_dir=f((4, n, 3)),
        pos0=f((n, 3)),
        vel0=f((n, 3)),
        spos=f((n, 3)),
        svel=f((n, 3)),
        kpos=f((4, n, 3)),
        kvel=f((4, n, 3)),
        pl0=f((2, 3)),
        spl=f((2, 3)),
        kpl=f((4, 2, 3)),
        force=f((n, 3)),
        payload_force=f(3),
        stage_payload_force=f(3),
        WL=f((6, 6)),
        q=f((n, 3)),
        J=f((n, 6)),
        apos=f((n, 3)),
        avel=f((n, 3)),
        rho=f((n, 3)),
        afree=f(6),
        prot0=f(7),
        sprot=f(7),
        kprot=f((4, 7)),
        srot=np.eye(3),
        pquat=f((1, 4)),
        r=f(n),
        rdot=f(n),
        comp=f(n),
        rhs=f(n),
        lam=f(n),
        lam_avg=f(n),
        slack=f(n),
        cand=np.zeros(n, dtype=np.bool_),
        active=np.zeros(n, dtype=np.bool_),
        G=f((6, 7)),
        z=f((2, 6)),
        dense=f((n, n + 1)),
        index=np.zeros(n, dtype=np.int64),
        taut_prev=np.zeros(n, dtype=np.bool_),
        lam_step=f(n),
        force_held=f((n, 3)),
        payload_push=f(3),
        accel_held=f((n, 3)),
    )


def state_shapes(n: int, m: int) -> dict[str, tuple[tuple[int, ...], type]]:
    """Each :class:`StateArrays` field's shape and dtype, for n UAVs and m obstacles."""
    f, i, b = np.float64, np.int64, np.bool_
    return {
        "time": ((1,), f),
        "step": ((1,), i),
        "uav_pos": ((n, 3), f),
        "uav_vel": ((n, 3), f),
        "euler": ((n, 3), f),
        "euler_rate": ((n, 3), f),
        "quat": ((n, 4), f),
        "body_rate": ((n, 3), f),
        "rotation": ((n, 3, 3), f),
        "payload_pos": ((3,), f),
        "payload_vel": ((3,), f),
        "payload_quat": ((4,), f),
        "payload_omega": ((3,), f),
        "payload_rotation": ((3, 3), f),
        "cable_anchor": ((n, 3), f),
        "tension": ((n, 3), f),
        "taut": ((n,), b),
        "impulse": ((n,), f),
        "slack_to_taut": ((1,), i),
        "uav_on_ground": ((n,), b),
        "payload_contact": ((1,), i),
        "thrust_applied": ((n,), f),
        "torque_applied": ((n, 3), f),
        "obstacle_center": ((m, 2), f),
        "uav_clearance": ((n, m), f),
        "cable_hits": ((n, m), b),
        "payload_hits": ((m,), b),
        "wind": ((3,), f),
        "cable_cut": ((n,), b),
        "rng": ((1,), np.uint64),
        "spare_normal": ((2,), f),
    }


class StateLayout(NamedTuple):
    """Where each :class:`StateArrays` field lies: every field of one dtype is a view into
    one flat buffer of that dtype, so a copy of the state is a copy of a few buffers."""

    buffers: tuple  # the flat buffers, one per dtype
    places: dict  # field -> (buffer index, start, shape)


def make_state(n: int, m: int) -> tuple[StateArrays, StateLayout]:
    """Allocate a zeroed state for n UAVs and m obstacles (identity attitudes) and its
    layout."""
    shapes = state_shapes(n, m)
    dtypes = list(dict.fromkeys(dtype for _, dtype in shapes.values()))
    sizes = dict.fromkeys(dtypes, 0)
    places = {}
    for name, (shape, dtype) in shapes.items():
        places[name] = (dtypes.index(dtype), sizes[dtype], shape)
        sizes[dtype] += math.prod(shape)
    buffers = tuple(np.zeros(sizes[dtype], dtype=dtype) for dtype in dtypes)
    arrays = {
        name: buffers[k][start : start + math.prod(shape)].reshape(shape)
        for name, (k, start, shape) in places.items()
    }
    arrays["quat"][:, 0] = 1.0
    arrays["rotation"][:] = np.eye(3)
    arrays["payload_quat"][0] = 1.0
    arrays["payload_rotation"][:] = np.eye(3)
    arrays["rng"][0] = 1
    return StateArrays(**arrays), StateLayout(buffers, places)

"""Shared fixtures and harnesses for the test suite."""

import numpy as np
import pytest

from tetherlift.sim import GRAVITY_M_S2, Cables, Payload, Simulator, UavTeam

PAPER_UAVS = np.array([[5.0, 3.0, 5.0], [4.0, -4.0, 5.0], [-6.0, -6.0, 5.0], [-1.0, 7.0, 5.0]])
PAPER_CABLES = [7.68, 7.55, 9.84, 8.66]


def ring(n: int, radius: float, height: float, phase: float = 0.0) -> np.ndarray:
    """n UAV positions on a horizontal circle, m."""
    a = phase + 2.0 * np.pi * np.arange(n) / n
    return np.stack([radius * np.cos(a), radius * np.sin(a), np.full(n, height)], axis=1)


class Holder:
    """Test harness: world-frame forces that pin each UAV at ``target`` (n, 3).

    Force = weight compensation + a stiff PID term (per unit mass). The integral carries the
    cable pull at rest, so the UAVs come to rest exactly on their targets.
    """

    def __init__(self, sim: Simulator, target: np.ndarray, kp=400.0, kd=60.0, ki=2000.0):
        self.sim, self.target = sim, np.array(target, dtype=float)
        self.kp, self.kd, self.ki = kp, kd, ki
        self.mass = sim.team.mass[:, None]
        self.integral = np.zeros_like(self.target)

    def force(self, state) -> np.ndarray:
        error = state.uav_pos - self.target
        self.integral += error * self.sim.dt
        weight = self.mass * GRAVITY_M_S2 * np.array([0.0, 0.0, 1.0])
        pid = -self.mass * (self.kp * error + self.kd * state.uav_vel + self.ki * self.integral)
        return weight + pid

    def run(self, seconds: float, every=None):
        sim = self.sim
        state = sim.state
        zero = np.zeros(sim.n)
        for k in range(round(seconds / sim.dt)):
            state = sim.step(zero, None, self.force(state))
            if every is not None:
                every(k, state)
        return state


def paper_simulator(cable_model="inextensible", payload_kg=6.0, cables_m=PAPER_CABLES, **kw):
    """The paper's Section V team and payload at their initial positions (repaired start)."""
    return Simulator(
        UavTeam.build(4, mass=4.0),
        Payload(payload_kg),
        Cables.build(cables_m, model=cable_model),
        uav_positions=PAPER_UAVS,
        payload_position=[0.0, 0.0, 0.0],
        **kw,
    )


@pytest.fixture
def paper_sim():
    """The paper's Section V simulator with inextensible cables."""
    return paper_simulator()

"""A seeded generator of random feasible scenarios, for testing the planner on layouts it was
not tuned for.

Each draw varies the team size (3-8), UAV and payload masses, the start formation (a jittered
ring of 2.5-6 m radius), the cable lengths, the target (25-45 m away in any direction) and up
to four cylinders along the route. Feasible means: the payload is within every UAV's lift
(at most 60 % of the team's spare thrust at hover), every cable reaches the payload hanging
below the ring, and every cylinder stands beside the route (its surface at least half the
ring radius off the route's centre line, so the team can pass by changing its formation) and
clear of the start and the target.
"""

from __future__ import annotations

import numpy as np

from tetherlift.scenarios.config import Scenario, validate_scenario


def random_scenario(seed: int) -> Scenario:
    """A random feasible scenario; the same seed gives the same scenario."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 9))
    uav_mass = float(rng.uniform(2.0, 5.0))
    radius = float(rng.uniform(2.5, 6.0))
    angle = 2.0 * np.pi * np.arange(n) / n + rng.uniform(-0.15, 0.15, n)
    ring = radius * (1.0 + rng.uniform(-0.1, 0.1, n))
    uavs = np.stack(
        [ring * np.cos(angle), ring * np.sin(angle), 5.0 + rng.uniform(-0.3, 0.3, n)], axis=1
    )
    lengths = np.linalg.norm(uavs[:, :2], axis=1) + rng.uniform(1.5, 4.0, n)
    payload_mass = float(rng.uniform(0.2, 0.6) * n * uav_mass * 0.6)
    heading = rng.uniform(0.0, 2.0 * np.pi)
    distance = float(rng.uniform(25.0, 45.0))
    route = np.array([np.cos(heading), np.sin(heading)])
    side = np.array([-route[1], route[0]])
    target = [*(distance * route), float(rng.uniform(5.0, 8.0))]
    obstacles = []
    for _ in range(int(rng.integers(0, 5))):
        r = float(rng.uniform(0.8, 2.0))
        offset = rng.choice([-1.0, 1.0]) * (r + radius * rng.uniform(0.5, 1.5))
        centre = rng.uniform(0.3, 0.75) * distance * route + offset * side
        speed = float(rng.uniform(0.0, 0.2))
        obstacles.append(
            {
                "center": centre.tolist(),
                "radius": r,
                "velocity": (speed * np.sign(offset) * side).tolist(),
            }
        )
    return validate_scenario(
        {
            "name": f"random-{seed}",
            "description": f"random feasible scenario, seed {seed}",
            "duration": distance / 1.5 + 38.0,
            "uav": {"mass": uav_mass},
            "uavs": uavs.tolist(),
            "payload": {"mass": payload_mass},
            "cables": {"lengths": lengths.tolist()},
            "obstacles": obstacles,
            "target": target,
            "hold": 3.0,
        },
        source=f"random-{seed}",
    )

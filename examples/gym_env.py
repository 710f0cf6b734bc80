"""The Gymnasium environment (the learn extra): random corrections for 200 steps (2 s).

Each step is 10 ms of the compiled loop; the action offsets each UAV's desired acceleration
(scaled by its limit), the observation is what the team knows, and ``info`` has the
estimated tension spread and the contacts.

    python examples/gym_env.py
"""

import gymnasium

import tetherlift.env  # noqa: F401  (registers tetherlift/Transport-v0)

env = gymnasium.make("tetherlift/Transport-v0", scenario="paper-sim-4uav")
obs, info = env.reset(seed=0)
total = 0.0
for _ in range(200):
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    total += reward
    if terminated or truncated:
        break
print(f"200 random steps: return {total:.2f}; observation shape {obs.shape}")
env.close()

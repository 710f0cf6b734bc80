"""The learning environments: API checkers, and the environment flies the real loop."""

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")  # the learn extra
pytest.importorskip("pettingzoo")

from gymnasium.utils.env_checker import check_env  # noqa: E402
from pettingzoo.test import parallel_api_test  # noqa: E402

import tetherlift.env  # noqa: E402
from tetherlift.env import TransportEnv, TransportParallelEnv  # noqa: E402
from tetherlift.scenarios.config import load_scenario  # noqa: E402
from tetherlift.scenarios.mission import build_loop  # noqa: E402

STEPS = 150  # environment steps of 10 ms


def test_gymnasium_make_gives_an_env_that_passes_the_checker():
    env = gymnasium.make(tetherlift.env.ENV_ID, scenario="paper-experiment-3uav")
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=1)
    assert env.observation_space.contains(obs)


def test_the_pettingzoo_env_passes_the_parallel_api_test():
    parallel_api_test(TransportParallelEnv("paper-experiment-3uav"), num_cycles=100)


def test_with_no_correction_the_env_flies_exactly_the_planners_flight():
    scenario = load_scenario("paper-sim-4uav")
    env = TransportEnv(scenario)
    obs, info = env.reset(seed=0)
    start = info["time_s"]
    for _ in range(STEPS):
        obs, reward, _, _, info = env.step(np.zeros((4, 3), np.float32))
    loop = build_loop(scenario)
    log = loop.run(start + STEPS * 0.01, log_every=10)
    np.testing.assert_array_equal(env.loop.sim.state.uav_pos, log.uav_pos[-1])
    target = np.array(scenario.goal)
    seen = loop.observation  # what the team measured at the start of the last step
    np.testing.assert_allclose(obs[:12].reshape(4, 3), seen.uav_pos - target, atol=1e-12)
    np.testing.assert_array_equal(obs[24:36].reshape(4, 3), loop.signals.cable.tension)
    assert info["progress"] > 0.3 and reward < info["progress"]  # flying on, spread costs


def test_a_constant_correction_moves_the_formation_that_way():
    env = TransportEnv("paper-sim-4uav")
    env.reset(seed=0)
    plain = TransportEnv("paper-sim-4uav")
    plain.reset(seed=0)
    push = np.zeros((4, 3), np.float32)
    push[:, 0] = 0.5  # half the acceleration limit, +x, for every UAV
    for _ in range(STEPS):
        env.step(push)
        plain.step(np.zeros((4, 3), np.float32))
    dx = env.loop.sim.state.uav_pos[:, 0] - plain.loop.sim.state.uav_pos[:, 0]
    assert np.all(dx > 0.1)


def test_actions_are_clipped_to_the_box_and_a_nan_action_ends_the_episode():
    clipped, beyond = TransportEnv("paper-experiment-3uav"), TransportEnv("paper-experiment-3uav")
    clipped.reset(seed=0)
    beyond.reset(seed=0)
    action = np.tile(np.float32([1.0, -1.0, 0.5]), (3, 1))
    for _ in range(20):
        a, *_ = clipped.step(action)
        b, *_ = beyond.step(action * np.float32([7.0, 7.0, 1.0]))
    assert np.array_equal(a, b)
    bad = action.copy()
    bad[1, 2] = np.nan
    _, _, terminated, _, info = clipped.step(bad)
    assert terminated and "diverged" in info

"""The learning environments: API checkers, and the environment flies the real loop."""

import re

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")  # the learn extra
pytest.importorskip("pettingzoo")

from gymnasium.utils.env_checker import check_env  # noqa: E402
from pettingzoo.test import parallel_api_test  # noqa: E402

import tetherlift.env  # noqa: E402
from tetherlift.env import TransportEnv, TransportParallelEnv  # noqa: E402
from tetherlift.errors import ConfigError  # noqa: E402
from tetherlift.scenarios.config import load_scenario  # noqa: E402
from tetherlift.scenarios.mission import build_loop  # noqa: E402

STEPS = 150  # environment steps of 10 ms


def test_gymnasium_make_gives_an_env_that_passes_the_checker():
    env = gymnasium.make(
        tetherlift.env.ENV_ID, scenario="paper-experiment-3uav", render_mode="rgb_array"
    )
    check_env(env.unwrapped)  # the render check included
    obs, _ = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    # a TimeLimit of the mission's duration, in environment steps
    assert env.spec.max_episode_steps == env.unwrapped.episode_steps
    scenario = load_scenario("paper-experiment-3uav")
    takeoff = scenario.takeoff.duration + scenario.takeoff.hold  # s before the planner
    assert env.spec.max_episode_steps == round((scenario.duration - takeoff) / 0.01)


def test_the_plan_view_is_rendered_and_moves_with_the_team():
    env = TransportEnv("paper-sim-4uav", render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    for _ in range(100):
        env.step(np.zeros((4, 3), np.float32))
    assert np.count_nonzero(np.any(env.render() != first, axis=2)) > 100  # pixels moved
    assert TransportEnv("paper-sim-4uav").render() is None  # no render_mode: nothing drawn
    with pytest.raises(ConfigError, match="render_mode"):
        TransportEnv("paper-sim-4uav", render_mode="human")


def test_the_seed_drives_the_sensor_noise_and_the_same_seed_flies_the_same():
    noisy = load_scenario("paper-sim-4uav").model_copy(deep=True)
    noisy = noisy.model_copy(
        update={"sensors": noisy.sensors.model_copy(update={"position_noise_m": 0.01})}
    )

    def flown(seed):
        env = TransportEnv(noisy)
        env.reset(seed=seed)
        for _ in range(20):
            obs, *_ = env.step(np.zeros((4, 3), np.float32))
        return obs

    assert np.array_equal(flown(0), flown(0))
    assert not np.array_equal(flown(0), flown(123))


def test_the_first_reward_is_on_the_scale_of_the_next():
    env = TransportEnv("paper-sim-4uav")
    env.reset(seed=0)
    rewards = [env.step(np.zeros((4, 3), np.float32))[1] for _ in range(5)]
    assert abs(rewards[0] - rewards[1]) < 1.0  # the first step's progress from a real start


def test_the_pettingzoo_env_passes_the_parallel_api_test():
    env = TransportParallelEnv("paper-experiment-3uav")
    parallel_api_test(env, num_cycles=100)
    assert env.possible_agents == ["uav_1", "uav_2", "uav_3"]  # numbered as the file numbers
    generated = TransportParallelEnv()  # a generated mission each reset
    parallel_api_test(generated, num_cycles=30)
    assert len(generated.possible_agents) == 4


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


def test_without_a_scenario_each_seed_draws_its_mission_and_the_same_seed_the_same():
    env = TransportEnv(max_obstacles=8)
    check_env(env)
    first, _ = env.reset(seed=11)
    mission = env.mission
    again, _ = env.reset(seed=11)
    assert env.mission == mission and np.array_equal(first, again)
    other, _ = env.reset(seed=12)
    assert env.mission.uavs != mission.uavs and not np.allclose(other, first)
    assert env.observation_space.contains(other)
    # a cup: five cylinders or more, each in its slot; the slots past them are zeros
    obs, _ = env.reset(seed=3, options={"layout": "cup", "team_class": "heavy"})
    m = len(env.mission.obstacles)
    assert m >= 5 and env.mission.uavs != mission.uavs
    radii = obs[9 * 4 + 4 * 8 :]
    np.testing.assert_array_equal(radii[:m], [o.radius for o in env.mission.obstacles])
    assert np.all(radii[m:] == 0.0) and np.all(obs[9 * 4 + 2 * m : 9 * 4 + 16] == 0.0)
    with pytest.raises(ConfigError, match="layout"):
        env.reset(seed=0, options={"layout": "maze"})
    with pytest.raises(ConfigError, match="uav_count"):
        TransportEnv(fault="rotor_loss")
    with pytest.raises(ConfigError, match="only without a scenario"):
        TransportEnv("paper-sim-4uav", layout="cup")


def test_a_generated_mission_without_cylinders_renders_and_its_slots_are_zeros():
    env = TransportEnv(render_mode="rgb_array", layout="clear")
    for seed in range(60):  # a clear layout has none to three cylinders
        obs, _ = env.reset(seed=seed)
        if not env.mission.obstacles:
            break
    assert not env.mission.obstacles
    assert env.render().shape[2] == 3  # no cylinder to be touching
    obs, *_ = env.step(np.zeros((4, 3), np.float32))
    assert obs.shape == (9 * 4 + 5 * 8,) and np.all(obs[9 * 4 :] == 0.0)


def test_a_released_cable_re_forms_the_team_and_the_episode_flies_on_as_tetherlift_run(
    tmp_path,
):
    env = TransportEnv()  # a generated mission
    env.reset(seed=0, options={"fault": "cable_release"})
    zero = np.zeros(env.action_space.shape, np.float32)
    losses, terminated, truncated = [], False, False
    while not (terminated or truncated):
        _, _, terminated, truncated, info = env.step(zero)
        losses += info.get("losses", [])
        assert "diverged" not in info, info["diverged"]
    assert len(losses) == 1
    assert re.fullmatch(r"UAV \d lost: cable released \(called at \d+\.\d\d s\)", losses[0])
    assert len(env.loop.crew) == env.n - 1  # the team flies on without it
    assert terminated and info["distance_m"] <= env.mission.target_tolerance
    # the same code flies the scenario file of the episode
    env.write_scenario(tmp_path / "episode.yaml")
    loop = build_loop(load_scenario(tmp_path / "episode.yaml"))
    loop.run(int(env.loop.sim.live_state.step[0]) * env.mission.dt, log_every=100)
    np.testing.assert_allclose(
        loop.sim.state.payload_pos, env.loop.sim.state.payload_pos, rtol=0, atol=1e-9
    )
    assert [text for _, text in loop.events] == losses


def test_a_diverged_episode_names_what_stopped_being_finite():
    env = TransportEnv("paper-experiment-3uav")
    env.reset(seed=0)
    bad = np.zeros((3, 3), np.float32)
    bad[0, 0] = np.nan
    _, _, terminated, _, info = env.step(bad)
    assert terminated
    assert re.fullmatch(r"the controller.s .* not finite at t = \d+\.\d{3} s", info["diverged"])
    assert "status" not in info["diverged"]

"""The vector environment: the same steps as Gymnasium's SyncVectorEnv over single ones."""

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")  # the learn extra

import tetherlift.env  # noqa: E402
from tetherlift.env import TransportEnv, TransportVectorEnv  # noqa: E402
from tetherlift.errors import ConfigError  # noqa: E402
from tetherlift.scenarios.config import load_scenario  # noqa: E402
from tetherlift.scenarios.phases import plan_start_s  # noqa: E402


def short_noisy_mission(flown_s: float = 0.3):
    """The lab experiment with noisy motion capture, ending ``flown_s`` after the take-off
    (30 environment steps), so that a few dozen steps see episodes end and restart."""
    scenario = load_scenario("paper-experiment-3uav")
    sensors = scenario.sensors.model_copy(update={"position_noise_m": 0.005})
    scenario = scenario.model_copy(update={"sensors": sensors})
    return scenario.model_copy(update={"duration": plan_start_s(scenario) + flown_s})


def test_the_vector_env_steps_as_gymnasiums_sync_vector_env_over_single_envs():
    scenario = short_noisy_mission()
    count, steps = 3, 75  # two episodes' ends (truncations at 30 steps) and restarts
    ours = gymnasium.make_vec(
        tetherlift.env.ENV_ID,
        num_envs=count,
        vectorization_mode="vector_entry_point",
        scenario=scenario,
    )
    assert isinstance(ours.unwrapped, TransportVectorEnv)
    theirs = gymnasium.make_vec(
        tetherlift.env.ENV_ID, num_envs=count, vectorization_mode="sync", scenario=scenario
    )
    assert ours.single_observation_space == theirs.single_observation_space
    assert ours.action_space == theirs.action_space
    a, a_info = ours.reset(seed=7)
    b, b_info = theirs.reset(seed=7)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(a_info["time_s"], b_info["time_s"])
    assert not np.allclose(a[0], a[1])  # each environment its own seed: its own noise
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, *ours.action_space.shape))
    ended = 0
    for k in range(steps):
        step_a = ours.step(actions[k].astype(np.float32))
        step_b = theirs.step(actions[k].astype(np.float32))
        assert ours.observation_space.contains(step_a[0])
        for x, y in zip(step_a[:4], step_b[:4], strict=True):  # obs, reward, ends
            np.testing.assert_allclose(x, y, rtol=0, atol=1e-9, err_msg=f"step {k}")
        info_a, info_b = step_a[4], step_b[4]
        assert sorted(info_a) == sorted(info_b), f"step {k}"
        for key in info_b:
            np.testing.assert_allclose(info_a[key], info_b[key], atol=1e-9, err_msg=key)
        ended += int(np.sum(step_a[2] | step_a[3]))
    assert ended == 2 * count  # every environment ended twice, and restarted


def test_the_first_batched_run_is_announced_once(monkeypatch):
    """The batched loop compiles apart from the single one: its first run goes through the
    compile notice (which speaks only if it is slow), later ones do not."""
    from contextlib import contextmanager

    import tetherlift.loop.closed_loop as closed_loop

    announced = []

    @contextmanager
    def notice(what, record):
        announced.append((what, record.name))
        yield

    monkeypatch.setattr(closed_loop, "compile_notice", notice)
    monkeypatch.setattr(closed_loop, "_BATCH_RUN_BEFORE", set())
    env = TransportVectorEnv(2, scenario=short_noisy_mission())
    env.reset(seed=1)
    for _ in range(3):
        env.step(np.zeros(env.action_space.shape, np.float32))
    assert announced == [("the batched closed loop", "compile_seconds_batch")]


def test_seeds_and_bad_arguments():
    scenario = short_noisy_mission()
    env = TransportVectorEnv(2, scenario=scenario)
    first, _ = env.reset(seed=[5, 5])
    assert np.array_equal(first[0], first[1])  # the same seed, the same noise
    single = TransportEnv(scenario)
    alone, _ = single.reset(seed=5)
    np.testing.assert_allclose(first[0], alone, rtol=0, atol=1e-12)
    with pytest.raises(ConfigError, match="seed"):
        env.reset(seed=[1, 2, 3])
    with pytest.raises(ConfigError, match="num_envs"):
        TransportVectorEnv(0, scenario=scenario)
    with pytest.raises(RuntimeError, match="before reset"):
        TransportVectorEnv(1, scenario=scenario).step(np.zeros((1, 3, 3), np.float32))


def test_generated_missions_batch_as_they_fly_alone():
    ours = TransportVectorEnv(3, fault="wind")  # lab sensors, gusts: every draw counts
    theirs = gymnasium.vector.SyncVectorEnv([lambda: TransportEnv(fault="wind")] * 3)
    a, _ = ours.reset(seed=2)
    b, _ = theirs.reset(seed=2)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
    missions = [env.mission for env in ours.envs]
    assert missions == [env.mission for env in theirs.envs]
    assert len({m.name for m in missions}) == 3  # each seed its own mission
    actions = np.random.default_rng(1).uniform(-1, 1, (20, *ours.action_space.shape))
    for k in range(20):
        step_a = ours.step(actions[k].astype(np.float32))
        step_b = theirs.step(actions[k].astype(np.float32))
        for x, y in zip(step_a[:4], step_b[:4], strict=True):
            np.testing.assert_allclose(x, y, rtol=0, atol=1e-9, err_msg=f"step {k}")


def test_batched_episodes_with_a_released_cable_re_form_and_fly_on():
    envs = TransportVectorEnv(3, fault="cable_release")
    envs.reset(seed=0)
    zero = np.zeros(envs.action_space.shape, np.float32)
    ended = np.zeros(3, bool)
    called = np.zeros(3, int)
    while not ended.all():
        _, _, terminated, truncated, info = envs.step(zero)
        assert "diverged" not in info
        for k in np.flatnonzero(info.get("_losses", np.zeros(3, bool)) & ~ended):
            called[k] += len(info["losses"][k])
        ended |= terminated | truncated
    assert np.all(called >= 1)  # each team called its loss, and none ended on it

"""``tetherlift bench sim|flight|loop|env|campaign|log``: figures, one JSON object per line.

``sim`` times the simulator alone; ``flight`` the closed loop of the simulator, motion capture
and the flight stack (observer, position and attitude laws) flying the same team in hover;
``loop`` the whole closed loop with the formation planner too, flying the team towards a
target 1 km away (so it cruises), with six cylinders for the 4-UAV team, on a ring wide
enough for the planner's spacing bands (neighbours 1.6 m apart or more); ``env`` the
learning environment's steps per second (:func:`bench_env`).

The benchmark team is n UAVs on a ring of radius 0.5 n^(1/2) + 2 m at 5 m above a 6 kg payload
hanging below the ring's centre, every cable taut with the same tension. Each UAV's thrust
carries its weight and an external force cancels its cable's pull, so the whole system is at
rest and every step solves all n cable constraints. The steps run in the compiled loop
(:meth:`Simulator.advance`); the Python ``step()`` call is timed separately.
"""

from __future__ import annotations

import json
import time

import numpy as np

from tetherlift.contracts import EstimatorSignals
from tetherlift.errors import ConfigError
from tetherlift.estimation.state_estimator import estimate_states
from tetherlift.jit import kernel
from tetherlift.loop import ClosedLoop
from tetherlift.loop.stack import PARTS
from tetherlift.plan.gains import PlannerGains
from tetherlift.sim import GRAVITY_M_S2, Cables, Cylinder, Payload, Simulator, UavTeam
from tetherlift.sim.sensors import LabSensors

DEFAULT_SIZES = (4, 8, 32, 128)


def held_ring(
    n: int,
    payload_mass_kg: float = 6.0,
    cable_model: str = "inextensible",
    obstacles=(),
    radius: float | None = None,
):
    """A simulator of n UAVs holding a payload at rest, with the inputs that keep it there.

    ``radius`` (m) defaults to 0.5 n^(1/2) + 2. Returns
    ``(sim, thrust (n,) N, external_force (n, 3) N)``.
    """
    radius = 0.5 * np.sqrt(n) + 2.0 if radius is None else radius
    height = 5.0
    a = 2.0 * np.pi * np.arange(n) / n
    uavs = np.stack([radius * np.cos(a), radius * np.sin(a), np.full(n, height)], axis=1)
    payload = np.zeros(3)
    lengths = np.linalg.norm(uavs - payload, axis=1)
    sim = Simulator(
        UavTeam.build(n, mass=4.0),
        Payload(payload_mass_kg),
        Cables.build(lengths, model=cable_model),
        uav_positions=uavs,
        payload_position=payload,
        obstacles=obstacles,
    )
    q = (uavs - payload) / lengths[:, None]
    tension = payload_mass_kg * GRAVITY_M_S2 / (n * q[0, 2])
    return sim, sim.team.weight, tension * q


def bench_sim(n: int, steps: int = 20_000, repeats: int = 5) -> dict:
    """Time the compiled step loop and the Python ``step()`` call for n UAVs."""
    sim, thrust, force = held_ring(n)
    torque = np.zeros((n, 3))
    sim.advance(10, thrust, torque, force)  # compile / load from cache
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        sim.advance(steps, thrust, torque, force)
        best = min(best, time.perf_counter() - t0)
    py_steps = max(200, steps // 20)
    t0 = time.perf_counter()
    for _ in range(py_steps):
        state = sim.step(thrust, torque, force)
    py = (time.perf_counter() - t0) / py_steps
    drift = float(
        np.max(
            np.abs(np.linalg.norm(state.uav_pos - state.payload_pos, axis=1) - sim.cables.length)
        )
    )
    return {
        "bench": "sim",
        "n_uavs": n,
        "us_per_step": round(best / steps * 1e6, 3),
        "us_per_python_step": round(py * 1e6, 3),
        "steps": steps,
        "all_taut": bool(np.all(state.taut)),
        "payload_drift_m": float(np.linalg.norm(state.payload_pos)),
        "cable_length_error_m": drift,
    }


def _best_run_s(loop: ClosedLoop, steps: int, repeats: int) -> float:
    """The fastest of ``repeats`` closed-loop runs of ``steps`` steps, s."""
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        loop.run(steps * loop.sim.dt, log_every=steps)
        best = min(best, time.perf_counter() - t0)
    return best


def bench_flight(n: int, steps: int = 20_000, repeats: int = 5) -> dict:
    """Time closed-loop steps (simulator, motion capture, flight stack) for n UAVs holding."""
    sim, _, _ = held_ring(n)
    loop = ClosedLoop(sim)
    loop.run(5.0, log_every=1000)  # compile / load from cache, and let the observer converge
    best = _best_run_s(loop, steps, repeats)
    state = sim.state
    error = np.linalg.norm(state.uav_pos - loop.ref.pos, axis=1)
    return {
        "bench": "flight",
        "n_uavs": n,
        "us_per_step": round(best / steps * 1e6, 3),
        "steps": steps,
        "max_position_error_m": float(error.max()),
        "all_taut": bool(state.taut.all()),
    }


def _bench_obstacles(n: int) -> list[Cylinder]:
    """Six cylinders off the 4-UAV team's route (both kinds of term are evaluated every
    step whether or not they are in range); none for larger teams."""
    if n != 4:
        return []
    return [
        Cylinder.build((30.0 * (k % 2) - 15.0, 20.0 * k), 1.0 + 0.3 * k, (0.2 * (k % 3), 0.0))
        for k in range(6)
    ]


@kernel
def _run_estimator(params, es, readings, obs, frame_every, steps):
    """``steps`` steps of the state estimator alone on the last readings, a frame arriving
    every ``frame_every`` steps (as the motion capture's rate gives them)."""
    signals = EstimatorSignals(readings, obs)
    for k in range(steps):
        for i in range(readings.frame_new.shape[0]):
            readings.frame_new[i] = k % frame_every == 0
            readings.frame_time[i] = readings.time[0]
        estimate_states(params, es, signals)
        readings.time[0] += params.dt


def _estimator_best_s(loop: ClosedLoop, frame_every: int, steps: int, repeats: int) -> float:
    params, state = loop.estimator
    readings, obs = loop.signals.readings, loop.signals.obs
    _run_estimator(params, state, readings, obs, frame_every, 1)  # compile / load from cache
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        _run_estimator(params, state, readings, obs, frame_every, steps)
        best = min(best, time.perf_counter() - t0)
    return best


def _parts_us(loop: ClosedLoop, steps: int, repeats: int) -> dict[str, float]:
    """Microseconds per call of each box of the loop alone (PARTS), on its buffers as they
    are; the simulator's last (it advances the truth under the last commands)."""
    order = [p for p in PARTS if p != "simulator"] + ["simulator"]
    timings = {}
    for name in order:
        call = loop.part(name, steps)
        call(1)  # compile / load from cache
        best = np.inf
        for _ in range(repeats):
            t0 = time.perf_counter()
            call(steps)
            best = min(best, time.perf_counter() - t0)
        timings[name] = round(best / steps * 1e6, 3)
    return {name: timings[name] for name in PARTS}


def bench_loop(n: int, steps: int = 20_000, repeats: int = 5, parts: bool = False) -> dict:
    """Time whole closed-loop steps (simulator, sensors, stack, planner) for n UAVs: with ideal
    full-state sensors (``us_per_step``), and with lab sensors and the team's state estimator
    (``us_per_step_lab``; ``lab_cost`` is their ratio, measured in the same run: the lab
    sensors' simulation and the estimator). ``estimator_us_per_step`` times the estimator
    alone on the lab loop's state (a frame at the motion capture's rate), and
    ``estimator_cost`` is what it adds to the ideal loop (its time over the ideal loop's).
    ``sim_us_per_step`` times the simulator alone on the same team and cylinders, held,
    and ``loop_over_sim`` is the ideal loop's time over it, both in this run.

    With ``parts``, ``parts_us`` gives each box of the lab loop alone, microseconds per call
    (sensors, estimator, planner, controller, air separation, loss monitor, simulator, one
    log row); the monitor runs every ``monitor_every_steps`` steps and a log row every
    ``log_every`` (10 in a run), every other box every step; ``parts_sum_us_per_step`` adds
    them up at those rates, to set beside ``us_per_step_lab``."""
    obstacles = _bench_obstacles(n)
    timings, speed = {}, 0.0
    ring = max(4.0, 1.6 * n / (2.0 * np.pi))  # m, neighbours at least 1.6 m apart
    sim, thrust, force = held_ring(n, obstacles=obstacles, radius=ring)
    torque = np.zeros((n, 3))
    sim.advance(10, thrust, torque, force)  # compile / load from cache
    timings["sim"] = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        sim.advance(steps, thrust, torque, force)
        timings["sim"] = min(timings["sim"], time.perf_counter() - t0)
    lab = LabSensors()
    for kind, sensors in (("ideal", None), ("lab", lab)):
        # Neighbours apart enough that the planner's spacing bands clear the bodies.
        sim, _, _ = held_ring(n, obstacles=obstacles, radius=ring)
        loop = ClosedLoop(sim, planner=PlannerGains(), target=(0.0, 1000.0, 5.0), sensors=sensors)
        loop.run(5.0, log_every=1000)  # compile / load from cache; the team starts to cruise
        timings[kind] = _best_run_s(loop, steps, repeats)
        if kind == "ideal":
            speed = float(np.linalg.norm(sim.state.uav_vel.mean(axis=0)))
        else:
            frame_every = lab.frame_steps(sim.dt)
            timings["estimator"] = _estimator_best_s(loop, frame_every, steps, repeats)
            lab_loop = loop
    row = {
        "bench": "loop",
        "n_uavs": n,
        "n_obstacles": len(obstacles),
        "us_per_step": round(timings["ideal"] / steps * 1e6, 3),
        "us_per_step_lab": round(timings["lab"] / steps * 1e6, 3),
        "lab_cost": round(timings["lab"] / timings["ideal"], 3),
        "estimator_us_per_step": round(timings["estimator"] / steps * 1e6, 3),
        "estimator_cost": round(1.0 + timings["estimator"] / timings["ideal"], 3),
        "sim_us_per_step": round(timings["sim"] / steps * 1e6, 3),
        "loop_over_sim": round(timings["ideal"] / timings["sim"], 3),
        "steps": steps,
        "centroid_speed_m_s": speed,
    }
    if parts:
        every = {"monitor": int(lab_loop.monitor.params.check_steps), "log": 10}
        per_call = _parts_us(lab_loop, steps, repeats)
        row["parts_us"] = per_call
        row["monitor_every_steps"] = every["monitor"]
        total = sum(us / every.get(name, 1) for name, us in per_call.items())
        row["parts_sum_us_per_step"] = round(total, 3)
    return row


def _env_steps_per_s(env, steps: int, repeats: int = 3) -> float:
    """Environment steps per second of ``env`` (a single or a vector environment: each of
    its environments counts), the best of ``repeats`` timings of ``steps`` calls of zero
    actions, after 20 untimed ones; restarts inside the timing count, as they do in
    training."""
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    count = getattr(env, "num_envs", 1)
    env.reset(seed=0)
    for _ in range(20):
        env.step(action)  # compile / load from cache
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(action)
            if count == 1 and (terminated or truncated):
                env.reset()
        best = min(best, time.perf_counter() - t0)
    return steps * count / best


def bench_env(steps: int = 5_000, num_envs: int = 0) -> dict:
    """Environment steps per second of ``tetherlift/Transport-v0`` on the paper's 4-UAV
    mission (10 control steps per environment step, no correction), resets not timed
    (``env_steps_per_s``). With ``num_envs`` B, also the vector environment of B missions
    (``vector_env_steps_per_s``, its ``steps`` / B calls counting B each) and Gymnasium's
    ``AsyncVectorEnv`` over as many single environments as there are cores, one process
    each (``async_env_steps_per_s``), all in this run: ``vector_over_async`` is their
    ratio. Each figure is the best of three timings: one timing of the vector environment
    gave anything from 13,000 to 24,000 env steps/s in three runs in a row on this 2-core
    machine."""
    import os

    import gymnasium

    from tetherlift.env import ENV_ID, TransportEnv

    env = TransportEnv("paper-sim-4uav")
    row = {
        "bench": "env",
        "n_uavs": env.n,
        "control_steps_per_env_step": env.control_steps,
        "env_steps_per_s": round(_env_steps_per_s(env, steps)),
        "steps": steps,
    }
    row["us_per_env_step"] = round(1e6 / row["env_steps_per_s"], 2)
    if num_envs < 1:
        return row
    vector = gymnasium.make_vec(
        ENV_ID, num_envs, vectorization_mode="vector_entry_point", scenario="paper-sim-4uav"
    )
    calls = max(1, steps // num_envs)
    vector_rate = _env_steps_per_s(vector, calls)
    workers = min(num_envs, os.cpu_count() or 1)
    processes = gymnasium.make_vec(
        ENV_ID, workers, vectorization_mode="async", scenario="paper-sim-4uav"
    )
    async_rate = _env_steps_per_s(processes, max(1, steps // workers))
    processes.close()
    return {
        **row,
        "num_envs": num_envs,
        "vector_env_steps_per_s": round(vector_rate),
        "async_envs": workers,
        "async_env_steps_per_s": round(async_rate),
        "vector_over_async": round(vector_rate / async_rate, 2),
        "vector_over_single": round(vector_rate / row["env_steps_per_s"], 2),
    }


def bench_campaign(missions: int = 32, jobs: int = 2) -> dict:
    """UAV-steps per second of a campaign of paper-sim-4uav missions (payload mass drawn
    from 4-8 kg) on a LocalCluster of ``jobs`` workers, the cluster's start and the loop's
    compilation (a first, untimed campaign) left out; the timed one includes starting its
    cluster (about 2 s), as a user's campaign does. Then the same missions flown one after
    the other in this process, as one worker flies them (``fly_point``): ``efficiency`` is
    the campaign's rate over ``jobs`` times that one worker's rate, measured in this run."""

    from tetherlift.studies.campaign import CampaignSpec, campaign_missions
    from tetherlift.studies.engine import fly_point, run_missions

    spec = CampaignSpec(
        name="bench", base="paper-sim-4uav", missions=missions, draws={"payload.mass": (4, 8)}
    )
    scenarios = [s for _, _, s in campaign_missions(spec)]
    steps = sum(len(s.uavs) * round(s.duration / s.dt) for s in scenarios)
    run_missions(scenarios[:jobs], lambda k, m: None, jobs)  # compile / load the cache
    t0 = time.perf_counter()
    run_missions(scenarios, lambda k, m: None, jobs)
    wall = time.perf_counter() - t0
    fly_point(scenarios[0])  # this process loads the loop from the cache, untimed
    t0 = time.perf_counter()
    for scenario in scenarios:
        fly_point(scenario)
    one_worker = steps / (time.perf_counter() - t0)
    rate = steps / wall
    return {
        "bench": "campaign",
        "n_uavs": 4,
        "missions": missions,
        "jobs": jobs,
        "uav_steps_per_s": round(rate),
        "seconds": round(wall, 2),
        "one_worker_uav_steps_per_s": round(one_worker),
        "efficiency": round(rate / (jobs * one_worker), 3),
    }


def bench_log(n: int, seconds: float = 90.0) -> dict:
    """What a large team's run leaves: a generated field-class mission of n UAVs (seed 1, a
    clear layout) flown ``seconds`` s at the default log rate, its three Parquet tables (MB)
    and the time to write them and the figures."""
    import tempfile
    from pathlib import Path

    from tetherlift.analysis.figures import write_figures
    from tetherlift.analysis.logfile import write_log
    from tetherlift.scenarios.generate import random_scenario
    from tetherlift.scenarios.mission import fly
    from tetherlift.studies.sweep import apply_settings

    base = random_scenario(1, team_class="field", layout="clear", uav_count=n)
    scenario = apply_settings(base, [f"duration={seconds}"])
    flight = fly(scenario)
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder)
        t0 = time.perf_counter()
        paths = write_log(out, flight.log, scenario)
        t1 = time.perf_counter()
        write_figures(flight.log, scenario, out)
        t2 = time.perf_counter()
        sizes = {p.stem + "_mb": round(p.stat().st_size / 1e6, 2) for p in paths}
    return {
        "bench": "log",
        "n_uavs": n,
        "simulated_s": seconds,
        "log_hz": round(1.0 / (scenario.dt * scenario.log_steps), 1),
        **sizes,
        "total_mb": round(sum(sizes.values()), 2),
        "flight_s": round(flight.wall_time_s, 1),
        "write_log_s": round(t1 - t0, 1),
        "figures_s": round(t2 - t1, 1),
    }


BENCHES = {"sim": bench_sim, "flight": bench_flight, "loop": bench_loop}


def run(
    target: str,
    sizes=DEFAULT_SIZES,
    steps: int = 20_000,
    missions: int = 64,
    jobs: int = 2,
    parts: bool = False,
    num_envs: int = 0,
) -> int:
    """Print one JSON line per size for ``target`` (a key of BENCHES, or ``env``: one line,
    its own mission, and the vector environment of ``num_envs``; ``campaign``: one line,
    ``missions`` on ``jobs`` workers). Returns the exit code."""
    if target == "env":
        print(json.dumps(bench_env(min(steps, 5_000), num_envs)), flush=True)
        return 0
    if target == "campaign":
        if missions < jobs or jobs < 1:
            raise ConfigError(
                f"--missions, --jobs: need missions >= jobs >= 1, got {missions}, {jobs}"
            )
        print(json.dumps(bench_campaign(missions, jobs)), flush=True)
        return 0
    if target == "log":
        for n in sizes:
            print(json.dumps(bench_log(n)), flush=True)
        return 0
    if parts and target != "loop":
        raise ConfigError(f"--parts: only with bench loop, got bench {target}")
    for n in sizes:
        extra = {"parts": True} if parts else {}
        print(json.dumps(BENCHES[target](n, steps=steps, **extra)), flush=True)
    return 0

"""Train a correction of the paper's planner with CMA-ES (the learn extra: ``cma``), and
compare it with the planner alone on held-out generated missions.

The policy reads only the environment's observation (what the team knows) and has three
numbers, the same for every UAV:

- ``route``: an acceleration along the direction from the team's centroid to the target,
  fading within 5 m of it;
- ``tension``: each UAV moves out from the centroid (or in, when negative) by how much its
  estimated cable tension exceeds the team's mean, relative to that mean;
- ``damping``: against each UAV's velocity relative to the team's mean velocity.

Each is a fraction of the planner's acceleration limit (the action's scale). With all three
zero the policy is the planner alone. CMA-ES searches them on the training seeds, all
candidates' missions stepped together in one vector environment; the best is then flown on
held-out seeds beside the planner alone, and the figures are printed as one JSON line.

    python examples/train_correction.py                    # about 3 min on 2 cores
    python examples/train_correction.py --generations 1 --popsize 2 --train 1 --held-out 1
"""

import argparse
import json
import warnings

import cma
import numpy as np

from tetherlift.env import TransportVectorEnv

UAVS = 4


def corrections(params: np.ndarray, obs: np.ndarray) -> np.ndarray:
    """Actions (B, n, 3) of policies ``params`` (B, 3) on observations ``obs`` (B, size)."""
    n = UAVS
    pos = obs[:, : 3 * n].reshape(-1, n, 3)  # m, relative to the target
    vel = obs[:, 3 * n : 6 * n].reshape(-1, n, 3)  # m/s
    tension = np.linalg.norm(obs[:, 6 * n : 9 * n].reshape(-1, n, 3), axis=2)[..., None]  # N
    centroid = pos.mean(axis=1, keepdims=True)
    distance = np.linalg.norm(centroid, axis=2, keepdims=True)
    route = -centroid / np.maximum(distance, 1e-9) * np.tanh(distance / 5.0)
    outward = pos - centroid
    outward /= np.maximum(np.linalg.norm(outward, axis=2, keepdims=True), 1e-9)
    mean = np.maximum(tension.mean(axis=1, keepdims=True), 1e-9)
    excess = (tension - mean) / mean
    relative_vel = vel - vel.mean(axis=1, keepdims=True)
    k = params[:, None, None, :]
    action = k[..., 0] * route + k[..., 1] * excess * outward - k[..., 2] * relative_vel
    return np.clip(action, -1.0, 1.0).astype(np.float32)


def returns(params: np.ndarray, seeds: list[int]) -> np.ndarray:
    """Each policy's return (P,) on each seed's generated mission (P, S): one episode each,
    every pair in one vector environment."""
    pairs = [(p, s) for p in range(len(params)) for s in seeds]
    env = TransportVectorEnv(len(pairs), uav_count=UAVS)
    obs, _ = env.reset(seed=[s for _, s in pairs])
    each = np.repeat(params, len(seeds), axis=0)
    total = np.zeros(len(pairs))
    done = np.zeros(len(pairs), dtype=bool)
    while not done.all():
        obs, reward, terminated, truncated, _ = env.step(corrections(each, obs))
        total += np.where(done, 0.0, reward)
        done |= terminated | truncated
    return total.reshape(len(params), len(seeds))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=8)
    parser.add_argument("--popsize", type=int, default=8)
    parser.add_argument("--train", type=int, default=4, help="training seeds 0..N-1")
    parser.add_argument("--held-out", type=int, default=8, help="held-out seeds 1000..")
    parser.add_argument("out", nargs="?", help="unused (the examples' test passes a folder)")
    args = parser.parse_args()
    train = list(range(args.train))
    held_out = list(range(1000, 1000 + args.held_out))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # cma's notes on small populations
        search = cma.CMAEvolutionStrategy(
            np.zeros(3), 0.2, {"popsize": args.popsize, "seed": 1, "verbose": -9}
        )
        for _ in range(args.generations):  # none: the planner alone against itself
            candidates = np.array(search.ask())
            search.tell(list(candidates), list(-returns(candidates, train).mean(axis=1)))
    best = np.asarray(search.result.xfavorite if args.generations else np.zeros(3))
    planner, policy = returns(np.stack([np.zeros(3), best]), held_out)
    print(
        json.dumps(
            {
                "params_route_tension_damping": [round(float(x), 4) for x in best],
                "held_out_seeds": held_out,
                "planner_alone_return": round(float(planner.mean()), 2),
                "with_correction_return": round(float(policy.mean()), 2),
                "missions_better": int(np.sum(policy > planner)),
                "planner_alone_returns": [round(float(x), 2) for x in planner],
                "with_correction_returns": [round(float(x), 2) for x in policy],
            }
        )
    )
    print(f"held-out return: planner alone {planner.mean():.1f}, corrected {policy.mean():.1f}")


if __name__ == "__main__":
    main()

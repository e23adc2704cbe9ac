"""RL rollouts on a Ray cluster: N actors, each holding a SoccerVectorEnv.

Each actor steps ``--envs`` matches together (in Rust, GIL released) with a
simple policy: home players chase the ball and kick at the goal, away
players act at random. An actor returns its rollout as arrays
(observations, actions, rewards, terminations) that a learner would consume;
the driver gathers them and prints throughput and episode results.

    python examples/ray_rollouts.py --actors 2 --envs 4 --steps 300
    python examples/ray_rollouts.py --address HEAD:6379 --actors 32

Needs Ray (``pip install '.[ray]' in the sos-soccer checkout``) and this package on every node.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np


class RolloutWorker:
    """One Ray actor: a vector env of ``num_envs`` matches and a policy."""

    def __init__(self, worker: int, num_envs: int, seed: int, **env_options):
        import sos_soccer_env

        self.env = sos_soccer_env.SoccerVectorEnv(num_envs, **env_options)
        self.n = self.env.players_per_team
        self.chase = sos_soccer_env.make_bot("chase")
        self.rng = np.random.default_rng([seed, worker])
        self.obs, _ = self.env.reset(seed=seed * 1_000_003 + worker * num_envs)

    def policy(self, obs: np.ndarray) -> np.ndarray:
        """(envs, players, 13) -> (envs, players, 4): chase at home, random away."""
        e, n = obs.shape[0], self.n
        home = self.chase.act(np.ascontiguousarray(obs[:, :n]).reshape(e * n, -1)).reshape(e, n, 4)
        low, high = self.env.single_action_space.low, self.env.single_action_space.high
        away = self.rng.uniform(low[self.n :], high[self.n :], size=home.shape).astype(np.float32)
        return np.concatenate([home, away], axis=1)

    def rollout(self, steps: int) -> dict[str, np.ndarray]:
        """``steps`` steps of every match, as (steps, envs, ...) arrays."""
        obs, act, rew, term = [], [], [], []
        scores = []
        for _ in range(steps):
            a = self.policy(self.obs)
            next_obs, r, terminated, _, infos = self.env.step(a)
            obs.append(self.obs)
            act.append(a)
            rew.append(r)
            term.append(terminated)
            if "game" in infos:
                scores.append(infos["game"]["score"][infos["_game"]])
            self.obs = next_obs
        return {
            "observations": np.stack(obs),
            "actions": np.stack(act),
            "rewards": np.stack(rew),
            "terminations": np.stack(term),
            "scores": np.concatenate(scores) if scores else np.zeros((0, 2), np.int64),
        }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--address", default=None, help="Ray cluster (default: RAY_ADDRESS or local)")
    p.add_argument("--actors", type=int, default=2)
    p.add_argument("--envs", type=int, default=4, help="matches per actor")
    p.add_argument("--steps", type=int, default=300, help="steps per rollout")
    p.add_argument("--rollouts", type=int, default=2, help="rollouts per actor")
    p.add_argument("--players", type=int, default=11, help="players per team")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    try:
        import ray
    except ImportError:
        print("error: this example needs Ray: pip install '.[ray]' in the sos-soccer checkout",
              file=sys.stderr)
        return 1
    if not ray.is_initialized():
        # Not ray.init: from a checkout, Ray's workers would import its source folder.
        from sos_soccer_env.cluster.ray_executor import init_ray

        init_ray(args.address, log_to_driver=False)
    Worker = ray.remote(num_cpus=0.5)(RolloutWorker)
    actors = [
        Worker.remote(i, args.envs, args.seed, players_per_team=args.players)
        for i in range(args.actors)
    ]
    t0 = time.perf_counter()
    steps = 0
    scores = []
    for k in range(args.rollouts):
        batches = ray.get([a.rollout.remote(args.steps) for a in actors])
        for b in batches:
            steps += b["rewards"].shape[0] * b["rewards"].shape[1]
            scores.append(b["scores"])
        shapes = {name: v.shape for name, v in batches[0].items()}
        print(f"rollout {k}: {len(batches)} actors, arrays per actor {shapes}")
    dt = time.perf_counter() - t0
    scores = np.concatenate(scores)
    print(
        f"{steps} env-steps ({steps * 2 * args.players} agent-steps) in {dt:.2f} s: "
        f"{steps / dt:.0f} env-steps/s; {len(scores)} games ended, "
        f"home scored {scores[:, 0].sum() if len(scores) else 0}, "
        f"away {scores[:, 1].sum() if len(scores) else 0}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

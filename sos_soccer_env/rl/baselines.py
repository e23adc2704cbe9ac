"""``sos-baselines``: RL baselines (Stable-Baselines3 PPO) on the same game (``rl`` extra).

::

    sos-baselines ppo --opponent chase|still|random|evolved:PATH|ppo:PATH|self \\
        --timesteps N --seed S --out DIR

One PPO policy is shared by the learner's players (``SharedTeamVecEnv``: every
player of every match is one sub-env, so a timestep is one player-cycle; a
game of 11 players is 3 300 timesteps). ``--opponent self`` plays against a
pool of the learner's own earlier snapshots: the pool starts with the initial
policy, gets a snapshot every ``--snapshot-every`` timesteps, keeps the first
and the last ``--pool-size - 1``, and every game draws its opponent uniformly.

The paper's fitness is strictly hierarchical (a goal is worth 10^7 coverage
points), which leaves almost no gradient for a learner that does not yet
score, so PPO trains on its own weights of the same per-cycle guideline
increments (``SHAPED_FITNESS``: coverage 0.001, near ball 0.01, kick 0.05,
ball towards goal 0.02, goal 1.0 per point; change them with ``--fitness``).
Observations and actions are normalized; games use rcssserver noise and a
start jitter of 1 m (``TRAIN_OPTIONS``), the same as the league's.

DIR gets ``model.zip`` (load it with ``PPOTeam.load`` or ``load_policy("ppo:DIR/model.zip")``),
``checkpoints/`` (SB3 CheckpointCallback), ``pool/`` (self-play snapshots),
``tb/`` (TensorBoard: ``tensorboard --logdir DIR/tb``) and ``run.json``
(arguments, env options, timesteps, games, wall time).
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
import time
from collections import deque
from pathlib import Path
from typing import Any

#: Reward weights of the PPO baseline, per guideline point (reward_mode "fitness"
#: divides by goal_weight, so these are the rewards themselves).
SHAPED_FITNESS: dict[str, float] = {
    "coverage_weight": 0.001,
    "near_ball_weight": 0.01,
    "kick_weight": 0.05,
    "ball_towards_goal_weight": 0.02,
    "goal_weight": 1.0,
}

#: Match options of training (and of the league): seeds matter through noise and jitter.
TRAIN_OPTIONS: dict[str, Any] = {"noise": True, "start_jitter": 1.0}


def _require_rl():
    try:
        import stable_baselines3  # noqa: F401
        import torch  # noqa: F401
    except ImportError as err:
        raise SystemExit(
            f"sos-baselines needs the 'rl' extra ({err.name} is missing): "
            "pip install 'sos-soccer[rl]'"
        ) from None


def make_callbacks(out: Path, env, pool, args, n_envs: int):
    from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback

    from sos_soccer_env.teams.policies import PPOTeam

    class GameStats(BaseCallback):
        """Logs the learner's games (goals, wins, shaped fitness) over the last 100 games."""

        def __init__(self):
            super().__init__()
            self.games: deque = deque(maxlen=100)
            self.total = 0

        def _on_step(self) -> bool:
            for info in self.locals["infos"]:
                game = info.get("game")
                if game is not None:
                    self.games.append(game)
                    self.total += 1
            return True

        def _on_rollout_end(self) -> None:
            if not self.games:
                return
            g = list(self.games)
            n = len(g)
            self.logger.record("game/goals_for", sum(x["goals_for"] for x in g) / n)
            self.logger.record("game/goals_against", sum(x["goals_against"] for x in g) / n)
            self.logger.record(
                "game/win_rate", sum(x["goals_for"] > x["goals_against"] for x in g) / n
            )
            self.logger.record(
                "game/loss_rate", sum(x["goals_for"] < x["goals_against"] for x in g) / n
            )
            self.logger.record("game/shaped_fitness_for", sum(x["fitness_for"] for x in g) / n)
            self.logger.record(
                "game/fitness_win_rate", sum(x["fitness_for"] > x["fitness_against"] for x in g) / n
            )
            self.logger.record("game/games", self.total)
            if pool is not None:
                self.logger.record("game/pool_size", len(pool))

    class SelfPlaySnapshots(BaseCallback):
        """Every ``every`` timesteps: a frozen copy of the policy joins the opponent pool."""

        def __init__(self, every: int):
            super().__init__()
            self.every = every
            self.next_at = every
            (out / "pool").mkdir(parents=True, exist_ok=True)

        def _on_step(self) -> bool:
            if self.num_timesteps >= self.next_at:
                self.next_at += self.every
                frozen = copy.deepcopy(self.model.policy)
                frozen.set_training_mode(False)
                pool.add(PPOTeam(frozen, normalize=True, name=f"self@{self.num_timesteps}"))
                self.model.save(out / "pool" / f"snapshot-{self.num_timesteps:09d}.zip")
            return True

    class TimeBudget(BaseCallback):
        """Stops learning once ``seconds`` of wall time have passed (the model is kept)."""

        def __init__(self, seconds: float):
            super().__init__()
            self.seconds = seconds
            self.start = time.perf_counter()

        def _on_training_start(self) -> None:
            self.start = time.perf_counter()

        def _on_step(self) -> bool:
            return time.perf_counter() - self.start < self.seconds

    stats = GameStats()
    callbacks = [
        stats,
        CheckpointCallback(
            save_freq=max(1, args.checkpoint_every // n_envs),
            save_path=str(out / "checkpoints"),
            name_prefix="ppo",
        ),
    ]
    if pool is not None:
        callbacks.append(SelfPlaySnapshots(args.snapshot_every))
    if args.time_budget:
        callbacks.append(TimeBudget(args.time_budget))
    return callbacks, stats


def train_ppo(args) -> dict:
    _require_rl()
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor

    from sos_soccer_env.rl.sb3 import OpponentPool, SharedTeamVecEnv
    from sos_soccer_env.teams.policies import PPOTeam

    torch.set_num_threads(args.threads)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fitness = dict(SHAPED_FITNESS)
    for item in args.fitness or []:
        key, _, value = item.partition("=")
        fitness[key] = float(value)
    options = {
        **TRAIN_OPTIONS,
        "normalize": True,
        "reward_mode": "fitness",
        "fitness": fitness,
        "max_cycles": args.max_cycles,
    }
    self_play = args.opponent == "self"
    pool = OpponentPool(max_size=args.pool_size) if self_play else None
    raw_env = SharedTeamVecEnv(
        args.num_matches,
        opponent=pool if self_play else args.opponent,
        learner_side=args.side,
        seed=args.seed,
        **options,
    )
    model_kwargs = dict(
        n_steps=args.n_steps,
        batch_size=args.batch_size,
        n_epochs=args.n_epochs,
        learning_rate=args.learning_rate,
        gamma=args.gamma,
        gae_lambda=0.95,
        ent_coef=args.ent_coef,
        seed=args.seed,
        device="cpu",
        verbose=args.verbose,
        tensorboard_log=str(out / "tb"),
    )
    model = PPO("MlpPolicy", VecMonitor(raw_env), **model_kwargs)
    if self_play:
        # The initial policy is the pool's first member; learn() draws the first games from it.
        frozen = copy.deepcopy(model.policy)
        frozen.set_training_mode(False)
        pool.add(PPOTeam(frozen, normalize=True, name="self@0"))
    callbacks, stats = make_callbacks(out, raw_env, pool, args, raw_env.num_envs)
    start = time.perf_counter()
    model.learn(
        total_timesteps=args.timesteps,
        callback=callbacks,
        progress_bar=not args.no_progress,
        tb_log_name="ppo",
    )
    wall = time.perf_counter() - start
    model.save(out / "model.zip")
    games = list(stats.games)
    summary = {
        "algorithm": "PPO (stable-baselines3 MlpPolicy, parameters shared by the players)",
        "opponent": args.opponent,
        "timesteps": int(model.num_timesteps),
        "games": raw_env.games_played,
        "seed": args.seed,
        "wall_s": round(wall, 1),
        "time_budget_s": args.time_budget,
        "stopped_by_time_budget": int(model.num_timesteps) < args.timesteps,
        "num_matches": args.num_matches,
        "learner_side": args.side,
        "env_options": options,
        "ppo": {k: v for k, v in model_kwargs.items() if k not in ("tensorboard_log", "verbose")},
        "self_play": {"snapshot_every": args.snapshot_every, "pool_size": args.pool_size}
        if self_play
        else None,
        "last_100_games": {
            "goals_for": sum(g["goals_for"] for g in games) / max(1, len(games)),
            "goals_against": sum(g["goals_against"] for g in games) / max(1, len(games)),
            "win_rate": sum(g["goals_for"] > g["goals_against"] for g in games)
            / max(1, len(games)),
        },
        "model": str(out / "model.zip"),
        "torch_threads": args.threads,
    }
    (out / "run.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="sos-baselines", description="RL baselines (Stable-Baselines3) for sos-soccer"
    )
    sub = parser.add_subparsers(dest="command", required=True)
    ppo = sub.add_parser("ppo", help="train PPO against a fixed opponent or in self-play")
    ppo.add_argument(
        "--opponent",
        default="chase",
        help="still, random, chase, evolved:PATH, ppo:PATH, or self (a pool of snapshots)",
    )
    ppo.add_argument("--timesteps", type=int, default=1_000_000, help="player-cycles to train")
    ppo.add_argument("--seed", type=int, default=0)
    ppo.add_argument("--out", default="runs/ppo", help="run directory")
    ppo.add_argument("--num-matches", type=int, default=8, help="matches played at once")
    ppo.add_argument("--side", choices=("home", "away", "both"), default="both")
    ppo.add_argument("--max-cycles", type=int, default=300)
    ppo.add_argument("--n-steps", type=int, default=64, help="rollout length per sub-env")
    ppo.add_argument("--batch-size", type=int, default=1408)
    ppo.add_argument("--n-epochs", type=int, default=5)
    ppo.add_argument("--learning-rate", type=float, default=3e-4)
    ppo.add_argument("--gamma", type=float, default=0.99)
    ppo.add_argument("--ent-coef", type=float, default=0.0)
    ppo.add_argument("--snapshot-every", type=int, default=200_000, help="self-play: timesteps")
    ppo.add_argument("--pool-size", type=int, default=8, help="self-play: snapshots kept")
    ppo.add_argument("--checkpoint-every", type=int, default=500_000, help="timesteps")
    ppo.add_argument(
        "--time-budget",
        type=float,
        default=None,
        metavar="SECONDS",
        help="stop after this much wall time even before --timesteps (run.json has the count)",
    )
    ppo.add_argument("--threads", type=int, default=1, help="torch threads")
    ppo.add_argument(
        "--fitness",
        action="append",
        metavar="KEY=VALUE",
        help="override a reward weight of SHAPED_FITNESS (e.g. goal_weight=2)",
    )
    ppo.add_argument("--no-progress", action="store_true", help="no progress bar")
    ppo.add_argument("--verbose", type=int, default=0)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.command == "ppo":
        for name in ("timesteps", "num_matches", "n_steps", "batch_size", "snapshot_every"):
            if getattr(args, name) < 1:
                print(f"sos-baselines: --{name.replace('_', '-')} must be >= 1", file=sys.stderr)
                return 2
        try:
            summary = train_ppo(args)
        except ValueError as err:
            print(f"sos-baselines: {err}", file=sys.stderr)
            return 2
        print(json.dumps(summary, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())

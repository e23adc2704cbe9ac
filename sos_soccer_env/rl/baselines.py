"""``sos-baselines``: RL baselines on the same game (``rl`` extra).

::

    sos-baselines train --algo ippo|mappo --reward scoring \\
        --opponents still,random,chase,positional,passing [--no-self-play] \\
        --timesteps N [--time-budget SECONDS] --seed S --out DIR

- ``ippo``: PPO with one network shared by the learner's players
  (Stable-Baselines3; ``SharedTeamVecEnv``: every player of every match is one
  sub-env, so a timestep is one player-cycle and a game of 11 players is
  3 300 timesteps). Each player's critic sees its own 13 inputs.
- ``mappo``: the same, with a centralized critic on the game's ``state()``
  (``rl/mappo.py``, TorchRL's PPO loss and GAE).

Reward: a preset of ``rl/rewards.py`` (default ``scoring``: goals plus
potential-based shaping of the ball's progress and of each player's distance
to the ball). The paper's fitness stays the evaluation.

Opponents (``rl/opponents.py``): ``--opponents`` is a ladder, easiest first
(bot names, ``evolved:PATH``, ``ppo:PATH``, ``NAME=SPEC``); the learner plays
the current rung until it scores ``--promote-at`` per game over its last
``--promote-window`` games against it, then the next; after the last rung
(unless ``--no-self-play``) every game draws from the ladder and the learner's
snapshots (one every ``--snapshot-every`` timesteps) by prioritized fictitious
self-play. ``--opponent X`` is the short form of a one-rung ladder without
self-play (``--opponent self``: self-play from the start).

Academy scenarios (docs/academy.md): ``--scenario NAME`` makes one the run's own game;
``--curriculum NAME,NAME,...`` trains on each in turn before it, moving on once a check
after an evaluation succeeds in ``--curriculum-success`` of ``--curriculum-games``
games (``rl/curriculum.py``; ``run.json``'s ``curriculum`` records every check).

Progress against fixed opponents: every ``--eval-every`` timesteps the learner
(deterministic) plays each of ``--eval-opponents`` on ``--eval-seeds`` fixed
seeds from both sides, noise on, 1 m jitter (the league's options). These
games are not trained on. ``curves.jsonl`` gets one line per opponent and
evaluation (timesteps, wall time, win rate, goals), TensorBoard gets
``eval/<opponent>/win_rate``, ``curves.png`` draws them, and the model with the
best mean points by the paper's rule (fitness) so far is ``best_model.zip``.

DIR gets ``model.zip`` (the last), ``best_model.zip``, ``curves.jsonl``,
``curves.png`` (with matplotlib), ``checkpoints/``, ``pool/`` (self-play
snapshots), ``tb/`` (``tensorboard --logdir DIR/tb``) and ``run.json``
(arguments, env options, timesteps, games, wall time, the schedule's record).
Every one of these files is written atomically, and a kill at any instant leaves a
``best_model`` that loads and is the best so far (``rl/resume.py``); a train command
holds an OS lock on DIR while it runs, so a second one on DIR is refused
(``rl/files.py``).
``sos-baselines restarts`` (``rl/restarts.py``) runs several independent attempts of
one train command within a budget and keeps the best.

Load a model with ``load_policy("ppo:DIR/best_model.zip")`` (IPPO) or
``load_policy("mappo:DIR/best_model.pt")`` (MAPPO).
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
import time
from collections import deque
from pathlib import Path

from sos_soccer_env import console
from sos_soccer_env.rl import files, resume
from sos_soccer_env.rl.curriculum import Curriculum, after_evaluation, game_env, next_game_env
from sos_soccer_env.rl.evaluation import (
    TRAIN_OPTIONS,
    Evaluator,
    plot_curves,
    read_curves,
    timings_summary,
)
from sos_soccer_env.rl.learning_rate import LearningRate
from sos_soccer_env.rl.rewards import reward_options
from sos_soccer_env.rl.train_options import (
    DefaultsHelpFormatter,
    add_train_arguments,
    check_train_args,
    ladder_specs,
    require_rl,
)

# -- opponents --------------------------------------------------------------------------


def build_schedule(args, normalize: bool = True):
    """The ``OpponentSchedule`` of the arguments (``--opponents``/``--opponent``)."""
    from sos_soccer_env.rl.opponents import OpponentSchedule
    from sos_soccer_env.study.league import parse_participant
    from sos_soccer_env.teams.policies import load_policy

    specs, self_play = ladder_specs(args)
    ladder = []
    for text in specs:
        name, spec = parse_participant(text)
        ladder.append((name, load_policy(spec, normalize=normalize)))
    return OpponentSchedule(
        ladder,
        promote_at=args.promote_at,
        window=args.promote_window,
        self_play=self_play,
        max_snapshots=args.pool_size,
        promote_by=args.promote_by,
    )


# -- IPPO (Stable-Baselines3) -----------------------------------------------------------


def make_callbacks(out: Path, schedule, evaluator, args, start: float, restored=None,
                   curriculum=None):  # fmt: skip
    """The IPPO run's callbacks. Each reads the env it trains on as ``training_env``
    (SB3 sets it at every ``learn``), since a curriculum's stages play in other envs."""
    from stable_baselines3.common.callbacks import BaseCallback

    from sos_soccer_env.teams.policies import PPOTeam

    class GameStats(BaseCallback):
        """Logs the learner's training games over the last 100 games, and the schedule."""

        def __init__(self):
            super().__init__()
            self.games: deque = deque(maxlen=100)

        def _on_step(self) -> bool:
            # A game's record is in the info of its match's first player.
            env = self.training_env.unwrapped
            for info in self.locals["infos"][:: env.players_per_team]:
                game = info.get("game")
                if game is not None:
                    self.games.append(game)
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
            self.logger.record("game/games", self.training_env.unwrapped.games_played)
            self.logger.record("schedule/stage", schedule.stage)
            self.logger.record("schedule/pool_size", len(schedule.pool()))

    class Snapshots(BaseCallback):
        """Every ``every`` timesteps a frozen copy of the policy joins the pool."""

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
                name = f"self@{self.num_timesteps}"
                schedule.add_snapshot(name, PPOTeam(frozen, normalize=True, name=name))
                files.write_atomic(out / "pool" / f"snapshot-{self.num_timesteps:09d}.zip",
                                   self.model.save)  # fmt: skip
            return True

    class Evaluation(BaseCallback):
        """Every ``every`` timesteps: the evaluation games, curves and the best model."""

        def __init__(self, every: int):
            super().__init__()
            self.every = every
            self.next_at = 0
            self.last_at: int | None = None  # the timesteps of the last evaluation
            self.moved_on = False  # its curriculum check passed the stage

        def evaluate(self) -> None:
            self.last_at = self.num_timesteps
            learner = PPOTeam(self.model.policy, normalize=False)
            records = evaluator.evaluate(
                learner, self.num_timesteps, time.perf_counter() - start
            )
            for name, r in records.items():
                self.logger.record(f"eval/{name}/win_rate", r["win_rate"])
                self.logger.record(f"eval/{name}/fitness_win_rate", r["fitness_win_rate"])
                self.logger.record(f"eval/{name}/goals_for", r["goals_for"])
                self.logger.record(f"eval/{name}/goals_against", r["goals_against"])
            score = evaluator.score(records)
            self.logger.record("eval/score", score)
            better = score > evaluator.best
            if better:
                evaluator.best = score
            if curriculum is not None and curriculum.due(self.num_timesteps):
                check = after_evaluation(curriculum, evaluator, learner, self.num_timesteps)
                self.logger.record("curriculum/stage", check["stage"])
                self.logger.record("curriculum/success_rate", check["success_rate"])
                self.moved_on = check["moved_on"]
            env = self.training_env.unwrapped
            # This evaluation's records are in curves.jsonl; its models, then the commit.
            resume.save_state(
                out, self.num_timesteps, self.model.save, ".zip",
                best_model=self.model.save if better else None,
                train_s=evaluator.training_seconds(time.perf_counter() - start),
                evaluation_s=evaluator.seconds, best=evaluator.best,
                schedule=resume.schedule_state(schedule), next_eval=self.next_at,
                next_snapshot=snapshots.next_at, games_played=env.games_played,
                rollout_s=timings.rollout_s, env_step_s=env.step_seconds,
                curriculum=None if curriculum is None else curriculum.state(),
            )  # fmt: skip

        def _on_step(self) -> bool:
            if self.num_timesteps >= self.next_at:
                self.next_at += self.every
                self.evaluate()
            # A passed stage ends this learn(), the rest of its rollout untrained on: the
            # next stage's game has other team sizes, so another env and buffer.
            return not self.moved_on

    class Timings(BaseCallback):
        """Wall time of the rollouts (env steps plus policy forwards) and the updates."""

        def __init__(self):
            super().__init__()
            self.rollout_s = 0.0
            self.started: float | None = None  # the running rollout's start

        def _on_rollout_start(self) -> None:
            self.started = time.perf_counter()

        def _on_rollout_end(self) -> None:
            self.rollout_s += time.perf_counter() - self.started
            self.started = None

        def _on_training_end(self) -> None:
            # A rollout a stop cut short (the time budget, a passed curriculum stage)
            # has no rollout end.
            if self.started is not None:
                self._on_rollout_end()

        def _on_step(self) -> bool:
            return True

    class Checkpoints(BaseCallback):
        """``checkpoints/ppo_<timesteps>_steps.zip`` every ``timesteps // num_envs``
        calls (SB3's CheckpointCallback's files and times), each written atomically."""

        def __init__(self, timesteps: int):
            super().__init__()
            self.timesteps = timesteps
            (out / "checkpoints").mkdir(parents=True, exist_ok=True)

        def _on_training_start(self) -> None:
            # At every learn(): a curriculum's stage has its own number of sub-envs.
            self.every = max(1, self.timesteps // self.training_env.num_envs)

        def _on_step(self) -> bool:
            if self.n_calls % self.every == 0:
                name = f"ppo_{self.num_timesteps}_steps.zip"
                files.write_atomic(out / "checkpoints" / name, self.model.save)
            return True

    class TimeBudget(BaseCallback):
        """Stops learning once ``seconds`` of training time (wall time less the
        evaluations) have passed (the model is kept)."""

        def __init__(self, seconds: float):
            super().__init__()
            self.seconds = seconds

        def _on_step(self) -> bool:
            return evaluator.training_seconds(time.perf_counter() - start) < self.seconds

    stats = GameStats()
    evaluation = Evaluation(args.eval_every)
    timings = Timings()
    snapshots = Snapshots(args.snapshot_every)
    if restored is not None:  # a resumed run: its counters go on
        evaluation.next_at = restored["next_eval"]
        evaluation.last_at = restored["timesteps"]
        snapshots.next_at = restored["next_snapshot"]
        timings.rollout_s = restored["rollout_s"]
    callbacks = [
        timings,
        stats,
        evaluation,
        Checkpoints(args.checkpoint_every),
        snapshots,
    ]
    if args.time_budget:
        callbacks.append(TimeBudget(args.time_budget))
    return callbacks, evaluation, timings


def learning_rate_callback(learning_rate, evaluator, start: float):
    """Sets ``learning_rate`` (the model's ``lr_schedule``) from the run's progress at
    the start of each rollout; SB3's update after the rollout reads it."""
    from stable_baselines3.common.callbacks import BaseCallback

    class LearningRateSchedule(BaseCallback):
        def _on_rollout_start(self) -> None:
            trained_s = evaluator.training_seconds(time.perf_counter() - start)
            learning_rate.at(self.num_timesteps, trained_s)

        def _on_step(self) -> bool:
            return True

    return LearningRateSchedule()


def anchor_callback(anchor):
    """Runs the warm start's anchor after every PPO update (a rollout starts after one)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class AnchorSteps(BaseCallback):
        def _on_rollout_start(self) -> None:
            if self.num_timesteps > 0:
                anchor.after_update(self.num_timesteps)

        def _on_step(self) -> bool:
            return True

    return AnchorSteps()


def with_env(model, env):
    """The PPO ``model`` on another ``SharedTeamVecEnv`` (a curriculum's next game). SB3
    ties the rollout buffer to the number of sub-envs and its ``set_env`` refuses
    another, so the model goes through save and load with the new env, SB3's own route
    for that: the same policy (actor and critic both read a player's 13 inputs, so both
    carry over), optimizer state and timesteps, a rollout buffer of the new size."""
    import io

    from stable_baselines3 import PPO

    from sos_soccer_env.rl.sb3 import SharedTeamVecMonitor

    saved = io.BytesIO()
    model.save(saved)
    saved.seek(0)
    return PPO.load(saved, env=SharedTeamVecMonitor(env), device="cpu",
                    tensorboard_log=model.tensorboard_log, verbose=model.verbose)  # fmt: skip


def train_ippo(args, out: Path, options: dict, schedule, evaluator, restored,
               curriculum=None) -> dict:  # fmt: skip
    """IPPO's run; ``restored`` is the resumed run's ``resume.load_state`` (or None),
    ``curriculum`` the run's ``rl.curriculum.Curriculum`` (or None)."""
    import torch
    from stable_baselines3 import PPO

    from sos_soccer_env.rl.sb3 import SharedTeamVecMonitor
    from sos_soccer_env.teams.policies import PPOTeam

    raw_env = game_env(args, options, schedule, curriculum,
                       0 if restored is None else restored["timesteps"])  # fmt: skip
    model_kwargs = dict(
        n_steps=args.n_steps,
        batch_size=args.batch_size,
        n_epochs=args.n_epochs,
        learning_rate=args.learning_rate,
        gamma=args.gamma,
        gae_lambda=args.gae_lambda,
        ent_coef=args.ent_coef,
        target_kl=args.target_kl,
        policy_kwargs={
            "net_arch": [args.hidden, args.hidden],
            "activation_fn": torch.nn.Tanh,
            "log_std_init": args.log_std_init,
        },
        seed=args.seed,
        device="cpu",
        verbose=args.verbose,
        tensorboard_log=str(out / "tb"),
    )
    start = time.perf_counter()  # the warm start counts against the time budget
    warm_start = None
    if restored is not None:
        # The clock goes on from the sittings before (their training and evaluations).
        start -= restored["train_s"] + restored["evaluation_s"]
        model = PPO.load(restored["model_path"], env=SharedTeamVecMonitor(raw_env), device="cpu",
                         tensorboard_log=str(out / "tb"), verbose=args.verbose)  # fmt: skip
        raw_env.games_played = restored["games_played"]
        raw_env.step_seconds = restored["env_step_s"]
    else:
        model = PPO("MlpPolicy", SharedTeamVecMonitor(raw_env), **model_kwargs)
    if args.warm_start:
        from sos_soccer_env.rl import imitation

        demos = imitation.demonstrations(args, options, schedule)
        warm_start = imitation.record(args, demos)
        warm_start |= imitation.clone_into_sb3(model.policy, demos, args.warm_start_epochs,
                                              args.seed)  # fmt: skip
        files.write_atomic(out / "warm_start.zip", model.save)  # where RL starts: the clone
        anchor = imitation.Anchor(
            imitation.sb3_actor_loss(model.policy, demos),
            imitation.sb3_actor_parameters(model.policy), len(demos.observations),
            until=args.warm_start_anchor, steps_per_update=args.warm_start_anchor_steps,
            seed=args.seed,
        )  # fmt: skip
    if restored is not None:
        resume.restore_schedule(schedule, restored["schedule"], out, PPOTeam, ".zip")
    else:
        # The initial policy is the self-play pool's first member (kept for a resume).
        frozen = copy.deepcopy(model.policy)
        frozen.set_training_mode(False)
        schedule.add_snapshot("self@0", PPOTeam(frozen, normalize=True, name="self@0"))
        (out / "pool").mkdir(parents=True, exist_ok=True)
        files.write_atomic(resume.snapshot_file(out, "self@0", ".zip"), model.save)
    callbacks, evaluation, timings = make_callbacks(
        out, schedule, evaluator, args, start, restored, curriculum
    )
    if warm_start is not None:
        callbacks.append(anchor_callback(anchor))
    # SB3's own schedules follow timesteps only; this one also follows --time-budget.
    learning_rate = LearningRate(args.learning_rate, args.lr_schedule, args.timesteps,
                                 args.time_budget)  # fmt: skip
    model.lr_schedule = learning_rate
    callbacks.append(learning_rate_callback(learning_rate, evaluator, start))

    def budget_left() -> bool:
        trained_s = evaluator.training_seconds(time.perf_counter() - start)
        return model.num_timesteps < args.timesteps and not (
            args.time_budget and trained_s >= args.time_budget
        )

    first_learn = True
    while True:  # one learn() a game: the curriculum's stages, then the run's own
        evaluation.moved_on = False
        model.learn(
            # A resumed model goes on counting (SB3 adds its num_timesteps to this).
            total_timesteps=max(0, args.timesteps - model.num_timesteps),
            reset_num_timesteps=first_learn and restored is None,
            callback=callbacks,
            progress_bar=not args.no_progress,
            tb_log_name="ippo",
        )
        first_learn = False
        if not (evaluation.moved_on and budget_left()):
            break
        raw_env = next_game_env(args, options, schedule, curriculum, model.num_timesteps,
                                raw_env)  # fmt: skip
        model = with_env(model, raw_env)
        model.lr_schedule = learning_rate
    training_end = time.perf_counter()
    if warm_start is not None:
        warm_start |= {"anchor_until": args.warm_start_anchor, "anchor_steps": anchor.steps_done}
    in_training = evaluator.seconds  # the evaluations so far ran inside rollouts
    if evaluation.last_at != model.num_timesteps:  # not evaluated at its last step already
        evaluation.evaluate()  # the final model's evaluation
    wall = time.perf_counter() - start
    files.write_atomic(out / "model.zip", model.save)
    return {
        "algorithm": "IPPO: PPO (stable-baselines3), one network shared by the players",
        "timesteps": int(model.num_timesteps),
        "games": raw_env.games_played,
        "wall_s": round(wall, 1),
        "timings_s": timings_summary(
            env_step=raw_env.step_seconds,
            rollout=timings.rollout_s - in_training,
            training=training_end - start - in_training,
            evaluation=evaluator.seconds,
            timesteps=int(model.num_timesteps),
        ),
        "ppo": {k: v for k, v in model_kwargs.items() if k not in ("tensorboard_log", "verbose")}
        | {
            "lr_schedule": args.lr_schedule,
            "whistle": args.whistle,
            "policy_kwargs": {
                "net_arch": [args.hidden, args.hidden],
                "activation_fn": "tanh",
                "log_std_init": args.log_std_init,
            }
        },
        "model": str(out / "model.zip"),
        "best_model": str(out / "best_model.zip"),
        "warm_start": warm_start,
    }


# -- the command ------------------------------------------------------------------------


def train(args) -> dict:
    """One sitting of a run in ``args.out``: refused (``ValueError``) before anything is
    written when a dependency or an opponent is missing or another command holds the
    directory; the whole sitting holds the directory's lock."""
    require_rl(args)
    import torch

    torch.set_num_threads(args.threads)
    out = Path(args.out)
    rewards = reward_options(args.reward)
    for section in ("fitness", "shaping"):
        for item in getattr(args, section) or []:
            key, sep, value = item.partition("=")
            try:
                rewards.setdefault(section, {})[key] = float(value)
            except ValueError:
                sep = ""
            if not sep:
                raise ValueError(f"--{section} takes KEY=NUMBER, got {item!r}")
    if args.scenario is not None:
        # The scenario's game (its own start jitter and length), noise on as in training.
        options = {"scenario": args.scenario, "noise": True, "normalize": True, **rewards}
    else:
        options = {**TRAIN_OPTIONS, "normalize": True, "max_cycles": args.max_cycles, **rewards}
    schedule = build_schedule(args)
    stages = None
    if args.curriculum:
        # The stages train on the run's rewards too; the side is the run's where a
        # scenario fixes none.
        stages = Curriculum(args.curriculum, args.curriculum_success, args.curriculum_games,
                            rewards, args.side)  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)
    with files.lock_directory(out, "sos-baselines"):
        return _train_locked(args, out, options, schedule, stages)


def _train_locked(args, out: Path, options: dict, schedule, curriculum) -> dict:
    if not args.resume:
        resume.save_args(out, args)
    restored = resume.load_state(out) if args.resume else None
    if curriculum is not None and restored is not None:
        curriculum.restore(restored["curriculum"])  # the stage it was at, its checks
    if restored is not None and args.algo == "mappo":
        from sos_soccer_env.rl.mappo import load_resumable

        # Refused before anything is written; train_mappo starts from what was read.
        restored["mappo_state"] = load_resumable(restored["model_path"])
    if restored is not None:
        resume.recover(out)  # a commit a kill cut short is finished first
    resume.remember_budget(out, args)
    evaluator = Evaluator(
        out, [s for s in args.eval_opponents.split(",") if s], args.eval_seeds, args.max_cycles,
        keep_until=None if restored is None else restored["timesteps"],
        scenario=args.scenario, side=args.side,
    )  # fmt: skip
    if restored is not None:
        evaluator.best = restored["best"]
        evaluator.seconds = restored["evaluation_s"]
    if args.algo == "ippo":
        result = train_ippo(args, out, options, schedule, evaluator, restored, curriculum)
    else:
        from sos_soccer_env.rl.mappo import train_mappo

        result = train_mappo(args, out, options, schedule, evaluator, restored, curriculum)
    curves = read_curves(evaluator.path)
    summary = {
        **result,
        "algo": args.algo,
        "reward": args.reward,
        "seed": args.seed,
        "time_budget_s": args.time_budget,
        "stopped_by_time_budget": result["timesteps"] < args.timesteps,
        "num_matches": args.num_matches,
        "learner_side": args.side,
        "scenario": args.scenario,
        "env_options": options,
        "schedule": schedule.state(),
        "curriculum": None if curriculum is None else curriculum.record(),
        "best_eval_score": round(evaluator.best, 4),
        "last_eval": [r for r in curves if r["timesteps"] == curves[-1]["timesteps"]],
        "torch_threads": args.threads,
        "command": "sos-baselines " + " ".join(sys.argv[1:]) if args.record_argv else None,
    }
    files.write_text(out / "run.json", json.dumps(summary, indent=2) + "\n")
    try:
        plot_curves(curves, out / "curves.png", title=f"{args.algo}, seed {args.seed}")
    except ImportError as err:
        print(f"sos-baselines: no curves.png ({err})", file=sys.stderr)
    return summary


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="sos-baselines", description="RL baselines (IPPO, MAPPO) for sos-soccer"
    )
    sub = parser.add_subparsers(dest="command", required=True)
    train_parser = sub.add_parser(
        "train", help="train IPPO or MAPPO against opponents", formatter_class=DefaultsHelpFormatter
    )
    add_train_arguments(train_parser)
    ppo = sub.add_parser(
        "ppo", help="the same as 'train --algo ippo'", formatter_class=DefaultsHelpFormatter
    )
    add_train_arguments(ppo)
    # Listed for --help; main() hands 'restarts' to rl/restarts.py's own parser.
    sub.add_parser(
        "restarts", add_help=False,
        help="independent attempts of one train command, the best kept "
        "(sos-baselines restarts --help)",
    )  # fmt: skip
    return parser


@console.command("sos-baselines")
def main(argv: list[str] | None = None) -> int:
    raw = sys.argv[1:] if argv is None else argv
    if raw[:1] == ["restarts"]:  # its own parser: the options it does not know are train's
        from sos_soccer_env.rl import restarts

        return restarts.main(raw[1:])
    args = build_parser().parse_args(argv)
    args.record_argv = argv is None
    if args.command == "ppo":
        args.algo = "ippo"
    if args.resume:
        defaults = vars(build_parser().parse_args([args.command]))
        defaults.update(algo=args.algo if args.command == "ppo" else defaults["algo"])
        try:
            args = resume.resumed_args(args, defaults)
        except ValueError as err:
            print(f"sos-baselines: {err}", file=sys.stderr)
            return 2
    error = check_train_args(args)
    if error:
        print(f"sos-baselines: {error}", file=sys.stderr)
        return 2
    try:
        summary = train(args)
    except (ValueError, FileNotFoundError) as err:  # a bad option, an opponent's missing file
        print(f"sos-baselines: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"sos-baselines: interrupted; `sos-baselines train --resume {args.out}` goes on "
              "from its last evaluation", file=sys.stderr)  # fmt: skip
        return 130
    print(summary_text(summary))
    return 0


def summary_text(summary: dict) -> str:
    """The three lines a train command ends with (four with a curriculum: how far it
    got); ``run.json`` holds every figure."""
    out = Path(summary["model"]).parent
    stopped = ", stopped by the time budget" if summary["stopped_by_time_budget"] else ""
    last = ", ".join(f"{r['opponent']} {r['fitness_win_rate']:.2f}" for r in summary["last_eval"])
    curriculum = summary.get("curriculum")
    return (
        f"sos-baselines: {summary['algo']} trained {summary['timesteps']:,} timesteps "
        f"({summary['games']:,} games) in {summary['wall_s']:.0f} s{stopped}\n"
        + (f"{curriculum['summary']}\n" if curriculum else "")
        + f"last evaluation, win rate by fitness: {last or 'none'}; "
        f"best evaluation score {summary['best_eval_score']}\n"
        f"models: {summary['model']}, {summary['best_model']}; curves: {out / 'curves.png'}; "
        f"every figure: {out / 'run.json'}"
    )


if __name__ == "__main__":
    sys.exit(main())

"""The options of ``sos-baselines train``: the parser's arguments and their checks.

Shared by the train command (``rl/baselines.py``) and ``sos-baselines restarts``
(``rl/restarts.py``), which parses an attempt's options before it starts one.
"""

from __future__ import annotations

import argparse

from sos_soccer_env.console import install_hint, missing_modules
from sos_soccer_env.rl import curriculum
from sos_soccer_env.rl.learning_rate import SCHEDULES
from sos_soccer_env.rl.rewards import REWARD_PRESETS

#: The bot ladder, easiest first (calibrated by sos-league: docs/bot-ladder.md).
LADDER = ("still", "random", "chase", "positional", "passing")

ALGOS = ("ippo", "mappo")


#: What every train command imports (import name: the 'rl' extra's package).
RL_MODULES = {"stable_baselines3": "stable-baselines3", "torch": "torch",
              "tensorboard": "tensorboard"}  # fmt: skip
#: IPPO's progress bar (Stable-Baselines3's, unless --no-progress).
PROGRESS_MODULES = {"tqdm": "tqdm", "rich": "rich"}
#: MAPPO's PPO pieces.
MAPPO_MODULES = {"torchrl": "torchrl", "tensordict": "tensordict"}


def rl_modules(args: argparse.Namespace | None = None) -> dict[str, str]:
    """The modules a train command with ``args`` needs (None: those every one needs)."""
    needed = dict(RL_MODULES)
    algo = getattr(args, "algo", None)
    if algo == "mappo":
        needed |= MAPPO_MODULES
    if algo == "ippo" and not getattr(args, "no_progress", False):
        needed |= PROGRESS_MODULES
    return needed


def require_rl(args: argparse.Namespace | None = None, command: str = "train") -> None:
    """A ``ValueError`` naming every missing package of the 'rl' extra that ``command``
    with ``args`` needs, and the install command (checked before anything is written)."""
    missing = missing_modules(rl_modules(args))
    if missing:
        what = command + (f" --algo {args.algo}" if getattr(args, "algo", None) else "")
        raise ValueError(
            f"{what} needs {', '.join(missing)} of the 'rl' extra, not installed here: "
            f"{install_hint('rl')}"
        )


class DefaultsHelpFormatter(argparse.HelpFormatter):
    """``--help`` with each option's default where it has one (argparse's
    ArgumentDefaultsHelpFormatter also writes "default: None" and options without help)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        # Identity, not equality: 0 and 0.0 are defaults to show (0 == False).
        unset = action.default is None or action.default is False
        if (action.option_strings and not unset and action.default is not argparse.SUPPRESS
                and "%(default)" not in text):  # fmt: skip
            text += " (default: %(default)s)"
        return text


def comma_list(text: str) -> list[str]:
    """A comma-separated option as its items (checked later, with the other options, so a
    bad name is one line naming what is allowed)."""
    return [item.strip() for item in text.split(",")]


def add_train_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--algo", choices=ALGOS, default="ippo", help="ippo (SB3) or mappo (TorchRL)")
    p.add_argument(
        "--scenario", default=None, metavar="NAME",
        help="train on an academy scenario (docs/academy.md): its game (team sizes, field, "
        "start, length, early ends; --max-cycles does not apply), its opponent as --opponent "
        "and as --eval-opponents unless given, --side both meaning its learner's side",
    )  # fmt: skip
    p.add_argument(
        "--curriculum", type=comma_list, default=None, metavar="NAMES",
        help="academy scenarios to train on before the run's own game, comma-separated, "
        "easiest first (rl/curriculum.py): each against its bot, on its learner's side, "
        "until a check after an evaluation succeeds in --curriculum-success of "
        "--curriculum-games games",
    )  # fmt: skip
    p.add_argument(
        "--curriculum-success", type=float, default=0.8, metavar="SHARE",
        help="the share of a check's games, in (0, 1], that passes a curriculum stage",
    )  # fmt: skip
    p.add_argument(
        "--curriculum-games", type=int, default=20, metavar="N",
        help="games of a curriculum stage's check (1..=1000), after each evaluation",
    )  # fmt: skip
    p.add_argument(
        "--reward", choices=tuple(REWARD_PRESETS), default="scoring",
        help="reward preset (rl/rewards.py); --shaping/--fitness KEY=VALUE change one option",
    )  # fmt: skip
    p.add_argument(
        "--opponents", default=",".join(LADDER),
        help="the opponent ladder, easiest first: bots, evolved:PATH, ppo:PATH, NAME=SPEC",
    )  # fmt: skip
    p.add_argument(
        "--self-play", action=argparse.BooleanOptionalAction, default=True,
        help="after the ladder: PFSP over the ladder and the learner's snapshots",
    )  # fmt: skip
    p.add_argument(
        "--opponent", default=None,
        help="short form: one fixed opponent (no ladder, no self-play), or 'self'",
    )  # fmt: skip
    p.add_argument("--promote-at", type=float, default=0.8, help="points per game to pass a rung")
    p.add_argument("--promote-window", type=int, default=100, help="games counted for it")
    p.add_argument(
        "--promote-by", choices=("goals", "fitness"), default="goals",
        help="what wins a game for the ladder and PFSP: more goals (a goalless draw is "
        "half), or the higher fitness (the paper's rule, as the evaluation and the league)",
    )  # fmt: skip
    p.add_argument("--timesteps", type=int, default=20_000_000, help="player-cycles to train")
    p.add_argument("--seed", type=int, default=0, help="training seed (torch, the games)")
    p.add_argument("--out", default="runs/ippo", help="run directory")
    p.add_argument(
        "--num-matches", type=int, default=128,
        help="matches played at once (x 11 players x --n-steps: the samples of a rollout)",
    )  # fmt: skip
    p.add_argument("--side", choices=("home", "away", "both"), default="both",
                   help="the side the learner plays (both: half its matches each)")  # fmt: skip
    p.add_argument("--max-cycles", type=int, default=300, help="cycles a game (the paper: 300)")
    p.add_argument("--n-steps", type=int, default=32, help="rollout length per sub-env")
    p.add_argument(
        "--batch-size", type=int, default=11264,
        help="minibatch, in player-steps (a quarter of the default rollout, 128 x 11 x 32)",
    )  # fmt: skip
    p.add_argument(
        "--n-epochs", type=int, default=2,
        help="passes over a rollout (the update is most of a run's time: BENCHMARKS.md)",
    )  # fmt: skip
    p.add_argument("--learning-rate", type=float, default=3e-4, help="Adam step size")
    p.add_argument(
        "--lr-schedule", choices=SCHEDULES, default="constant",
        help="the learning rate over the run: constant, or linear from --learning-rate "
        "towards 0 at its end (--timesteps or --time-budget, whichever comes first; a "
        "--resume with a larger budget stretches the rest of the schedule)",
    )  # fmt: skip
    p.add_argument("--gamma", type=float, default=0.99, help="discount a cycle")
    p.add_argument(
        "--whistle", choices=("truncation", "termination"), default="termination",
        help="the final whistle in the value targets: the end of the task (no value after "
        "it; the default, with which every documented run was made), or a time limit, "
        "bootstrapped from the last observation (and MAPPO's critic without the clock; "
        "issue 37: right for a clock-blind critic, its learning curve not yet measured)",
    )  # fmt: skip
    p.add_argument(
        "--critic", choices=("player", "team"), default=None,
        help="MAPPO's critic: one value for the team (the default, with which every "
        "documented run was made), or a value per player (from the state, one output a "
        "player; issue 37, its learning curve not yet measured); IPPO's is each player's "
        "own (player)",
    )  # fmt: skip
    p.add_argument("--gae-lambda", type=float, default=0.95, help="GAE's lambda")
    p.add_argument("--ent-coef", type=float, default=0.0, help="entropy bonus weight")
    p.add_argument(
        "--target-kl", type=float, default=None,
        help="stop an update's epochs once the approximate KL to the rollout's policy "
        "exceeds 1.5 x this (SB3's rule; off by default)",
    )  # fmt: skip
    p.add_argument("--hidden", type=int, default=64, help="units of each of the 2 hidden layers")
    p.add_argument(
        "--log-std-init", type=float, default=-1.0,
        help="initial log standard deviation of the actions (normalized units)",
    )  # fmt: skip
    p.add_argument("--snapshot-every", type=int, default=2_000_000, help="timesteps")
    p.add_argument("--pool-size", type=int, default=8, help="self-play snapshots kept")
    p.add_argument("--checkpoint-every", type=int, default=5_000_000, help="timesteps")
    p.add_argument("--eval-every", type=int, default=1_000_000, help="timesteps")
    p.add_argument(
        "--eval-opponents", default=",".join(LADDER),
        help="the teams every evaluation plays (the same specs as --opponents)",
    )  # fmt: skip
    p.add_argument("--eval-seeds", type=int, default=10, help="seeds a side and opponent")
    p.add_argument(
        "--time-budget", type=float, default=None, metavar="SECONDS",
        help="stop after this much training time (wall time less the evaluation games) even "
        "before --timesteps (run.json has the count)",
    )  # fmt: skip
    p.add_argument(
        "--threads", type=int, default=1,
        help="torch threads: 2 on a quiet 2-core machine measured 5-27%% faster, but "
        "on busy cores 2 measured 10x slower than 1 (BENCHMARKS.md)",
    )  # fmt: skip
    p.add_argument(
        "--fitness", action="append", metavar="KEY=VALUE",
        help="override a fitness weight of the reward preset (e.g. goal_weight=2)",
    )  # fmt: skip
    p.add_argument(
        "--shaping", action="append", metavar="KEY=VALUE",
        help="override a shaping option of the reward preset (e.g. ball_approach=0.5)",
    )  # fmt: skip
    p.add_argument(
        "--warm-start", default=None, metavar="SPEC",
        help="behaviour-clone this team (a bot, evolved:PATH, ppo:PATH) before RL "
        "(rl/imitation.py); the run then counts as kickstarted, not from scratch",
    )  # fmt: skip
    p.add_argument("--warm-start-games", type=int, default=10,
                   help="the teacher's games a match for the warm start")  # fmt: skip
    p.add_argument("--warm-start-epochs", type=int, default=30,
                   help="passes over the teacher's games")  # fmt: skip
    p.add_argument(
        "--warm-start-anchor", type=int, default=20_000_000, metavar="STEPS",
        help="after each update, a few steps back towards the teacher, fading out at "
        "STEPS player-steps (0: none)",
    )  # fmt: skip
    p.add_argument("--warm-start-anchor-steps", type=int, default=4,
                   help="the anchor's minibatch steps after an update, at its start")  # fmt: skip
    p.add_argument(
        "--resume", default=None, metavar="DIR",
        help="go on with the run in DIR from its last evaluation (rl/resume.py); only "
        "--time-budget and --timesteps may change",
    )  # fmt: skip
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--verbose", type=int, default=0, help="SB3's verbosity (IPPO; 0: quiet)")


def apply_scenario(args) -> str | None:
    """``--scenario``'s opponent as ``--opponent`` and ``--eval-opponents`` where not
    given, and ``--side both`` as its learner's side where its rules fix one (an error
    message for an unknown name). Idempotent: a resumed run's stored args stay."""
    name = getattr(args, "scenario", None)
    if name is None:
        return None
    from sos_soccer_env.envs.config import get_scenario

    try:
        played = get_scenario(name)
    except ValueError as err:
        return f"--scenario: {err}"
    if args.warm_start:
        # The warm start's teacher games are whole games of max_cycles (rl/imitation.py).
        return "--warm-start does not go with --scenario (its episodes may end early)"
    if args.opponent is None:
        args.opponent = played["opponent"]
    if args.eval_opponents == ",".join(LADDER):
        args.eval_opponents = played["opponent"]
    if args.side == "both" and played["config"].get("episode"):
        args.side = played["learner"]
    return None


_POSITIVE = (
    "timesteps", "num_matches", "n_steps", "batch_size", "n_epochs", "snapshot_every",
    "checkpoint_every", "eval_every", "eval_seeds", "promote_window", "hidden", "max_cycles",
    "pool_size", "threads", "warm_start_games", "warm_start_epochs", "warm_start_anchor_steps",
)  # fmt: skip


def ladder_specs(args) -> tuple[list[str], bool]:
    """The opponent ladder's specs and whether self-play follows it, from
    ``--opponents``/``--self-play`` or the short form ``--opponent SPEC|self``."""
    if args.opponent is not None:
        return ([] if args.opponent == "self" else [args.opponent]), args.opponent == "self"
    return [s for s in args.opponents.split(",") if s], args.self_play


def check_train_args(args) -> str | None:
    """The first bad value among the train options, as a message (None: all good). A
    ``--scenario`` fills in its opponent, evaluation opponents and learner side; with
    ``--curriculum`` the scenario is the run's own game, played after the curriculum's."""
    error = apply_scenario(args) or curriculum.check_args(args)
    if error:
        return error
    for name in _POSITIVE:
        if getattr(args, name) < 1:
            return f"--{name.replace('_', '-')} must be >= 1"
    if args.warm_start_anchor < 0:
        return f"--warm-start-anchor must be >= 0 (0: none), got {args.warm_start_anchor}"
    if not 0.0 <= args.gamma <= 1.0:
        return f"--gamma must be in [0, 1], got {args.gamma}"
    if args.algo == "ippo" and args.critic == "team":
        return "--critic team is MAPPO's (IPPO's critic is each player's own, from its inputs)"
    if args.critic is None:
        args.critic = "team" if args.algo == "mappo" else "player"
    return None

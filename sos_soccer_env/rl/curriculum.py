"""A curriculum of academy scenarios before the run's own game: ``--curriculum`` (issue 40).

``sos-baselines train --curriculum penalty-empty-goal,empty-goal [--curriculum-success
0.8] [--curriculum-games 20]`` plays the listed scenarios (docs/academy.md), in order,
before the game the other flags set up (the run's own: by default the full game
against its opponent ladder). Each stage trains on its scenario's game against the
scenario's bot, on its learner's side, noise on, as ``--scenario`` does. After each
evaluation of a stage (every ``--eval-every`` player-steps, the run's own evaluation
on the run's own game first), the current policy (its mean action) plays a check:
``--curriculum-games`` games of the scenario against its bot on seeds of their own;
once its share of successes (it leads on goals when the episode ends, the academy's
``success``) reaches ``--curriculum-success``, the run moves to the next stage. After
the last one it trains on its own game for the rest of ``--timesteps`` /
``--time-budget``; a stage that never passes uses the whole budget. The GA's
``sos-evolve train --curriculum`` has the same rule, checked after each generation.

The networks carry over between stages: every player has the 13 inputs and 4
outputs, and one actor is shared by the players, whatever the team sizes. What a
game's team sizes fix (the number of sub-envs, SB3's rollout buffer, MAPPO's critic
state) is rebuilt at a stage change by the trainers (``rl/baselines.py``,
``rl/mappo.py``).

``Curriculum`` is plain data apart from the check's games: ``state()`` goes into each
evaluation's commit (``rl/resume.py``), so a resumed run goes on at the stage it
was at, and ``record()`` into ``run.json``.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

#: Most scenarios in a curriculum, and most games of a check (the GA's limits).
MAX_STAGES = 64
MAX_CHECK_GAMES = 1000

#: The check games' seeds: check k (counted over the run) plays
#: ``CHECK_FIRST_SEED + k * MAX_CHECK_GAMES + i`` for its games i, so no two checks
#: share a seed, and none is an evaluation seed (900 000 on) or a training game's
#: first seed (``--seed`` plus the match, plus the timesteps where a resume or a stage
#: change drew the games afresh); the games after those follow SplitMix64 steps, which
#: land anywhere in the 64 bits.
CHECK_FIRST_SEED = 2**62


def scenarios_problem(names: list[str]) -> str | None:
    """What is wrong with ``--curriculum``'s names (None: nothing): the first that is no
    scenario, with the scenarios there are."""
    from sos_soccer_env.envs.config import scenario_names

    known = ", ".join(scenario_names())
    if not any(names):
        return f"--curriculum needs scenario names, comma-separated, of {known}"
    for name in names:
        if name not in scenario_names():
            return f"--curriculum: {name!r} is not a scenario; the scenarios are {known}"
    if len(names) > MAX_STAGES:
        return f"--curriculum has {len(names)} scenarios, at most {MAX_STAGES}"
    return None


def check_args(args) -> str | None:
    """The first bad curriculum option as a message (None: all good). The bar and the
    check's games are checked with or without a curriculum, as sos-evolve does;
    ``--curriculum none`` is no curriculum."""
    success = float(args.curriculum_success)
    if not (math.isfinite(success) and 0.0 < success <= 1.0):
        return f"--curriculum-success must be a share in (0, 1], got {args.curriculum_success}"
    if not 1 <= args.curriculum_games <= MAX_CHECK_GAMES:
        return (
            f"--curriculum-games must be an integer in 1..={MAX_CHECK_GAMES}, "
            f"got {args.curriculum_games}"
        )
    if args.curriculum == ["none"]:
        args.curriculum = None
    if args.curriculum is None:
        return None
    problem = scenarios_problem(args.curriculum)
    if problem:
        return problem
    if args.warm_start:
        # Both decide where RL starts, and the warm start's anchor would pull the actor
        # towards the teacher's full games while a stage trains on another game.
        return "--warm-start does not go with --curriculum: each is a way to start; choose one"
    return None


class Curriculum:
    """The stages of ``--curriculum`` and every check so far.

    ``scenarios``: the names, played in order; ``success``: the share of a check's
    ``games`` to pass a stage; ``rewards``: the run's reward options (each stage
    trains on them too); ``side``: the run's ``--side``, for a scenario whose rules fix
    no learner side (``5v5-half``, ``full-game``)."""

    def __init__(self, scenarios: list[str], success: float, games: int,
                 rewards: dict[str, Any], side: str):  # fmt: skip
        from sos_soccer_env.envs.config import get_scenario

        self.scenarios = list(scenarios)
        self.success = success
        self.games = games
        self.rewards = rewards
        self._scenarios = {name: get_scenario(name) for name in self.scenarios}
        self._run_side = side
        #: The stage being trained: an index into ``scenarios``; ``len(scenarios)``
        #: once they are passed (the run's own game).
        self.stage = 0
        #: Every check: timesteps, stage, scenario, games, successes, rate, seeds, moved on.
        self.checks: list[dict[str, Any]] = []
        #: Wall time of the checks' games (counted as evaluation time, not training).
        self.seconds = 0.0

    @property
    def done(self) -> bool:
        """Every scenario passed: the run plays its own game."""
        return self.stage >= len(self.scenarios)

    def due(self, timesteps: int) -> bool:
        """Whether an evaluation at ``timesteps`` is followed by a check: the curriculum
        lasts, and this step count has none yet (a run's last evaluation, or a resumed
        run's first, can come at the step count of the one before; a second check there
        would be a second chance at the bar on other seeds)."""
        return not self.done and not (self.checks and self.checks[-1]["timesteps"] == timesteps)

    @property
    def scenario(self) -> str | None:
        return None if self.done else self.scenarios[self.stage]

    def side(self) -> str:
        """The learner's side in the current stage: the scenario's where its rules fix
        one, else the run's ``--side``."""
        played = self._scenarios[self.scenario]
        return played["learner"] if played["config"].get("episode") else self._run_side

    def options(self) -> dict[str, Any]:
        """The current stage's env options: its game, noise on (as ``--scenario``)."""
        return {"scenario": self.scenario, "noise": True, "normalize": True, **self.rewards}

    def opponent(self) -> str:
        """The current stage's opponent: the scenario's bot."""
        return self._scenarios[self.scenario]["opponent"]

    def check_games(self, learner, opponent) -> list[tuple[Any, Any, int]]:
        """The next check's (home, away, seed) games, the learner on the stage's side
        (``both``: home in the even games, away in the odd ones)."""
        first = CHECK_FIRST_SEED + len(self.checks) * MAX_CHECK_GAMES
        side = self.side()
        games = []
        for i in range(self.games):
            home = side == "home" or (side == "both" and i % 2 == 0)
            games.append((learner, opponent, first + i) if home else (opponent, learner, first + i))
        return games

    def check(self, learner, timesteps: int) -> dict[str, Any]:
        """The current stage's check with ``learner`` (a team in raw units, as the
        evaluation's); records it and moves to the next stage when it passes."""
        from sos_soccer_env.study.league import play_games
        from sos_soccer_env.teams.policies import load_policy

        started = time.perf_counter()
        opponent = load_policy(self.opponent())
        games = self.check_games(learner, opponent)
        # The run's own torch threads (--threads), as the evaluation's games.
        results = play_games(games, threads=None, scenario=self.scenario, noise=True)
        successes = 0
        for (home, _, _), result in zip(games, results):
            me = 0 if home is learner else 1
            successes += result["score"][me] > result["score"][1 - me]
        rate = successes / len(games)
        record = {
            "timesteps": int(timesteps),
            "stage": self.stage,
            "scenario": self.scenario,
            "games": len(games),
            "successes": successes,
            "success_rate": rate,
            "first_seed": games[0][2],
            "moved_on": rate >= self.success,
        }
        self.checks.append(record)
        if record["moved_on"]:
            self.stage += 1
        self.seconds += time.perf_counter() - started
        return record

    # -- records -------------------------------------------------------------------

    def state(self) -> dict[str, Any]:
        """What a resume needs (``restore``): the stage and the checks."""
        return {"stage": self.stage, "checks": list(self.checks), "check_s": self.seconds}

    def restore(self, state: dict[str, Any]) -> None:
        self.stage = state["stage"]
        self.checks = list(state["checks"])
        self.seconds = state["check_s"]

    def passed(self) -> list[dict[str, Any]]:
        """The checks that moved the run on, one a passed stage."""
        return [c for c in self.checks if c["moved_on"]]

    def record(self) -> dict[str, Any]:
        """``run.json``'s ``curriculum``: the options, how far it got, every check."""
        passed = self.passed()
        return {
            "scenarios": self.scenarios,
            "success": self.success,
            "games": self.games,
            "stages_passed": len(passed),
            # The player-steps from which the run trained on its own game (None: never).
            "own_game_from": passed[-1]["timesteps"] if self.done else None,
            "stage_changes": [
                {
                    "timesteps": c["timesteps"],
                    "passed": c["scenario"],
                    "success_rate": c["success_rate"],
                    "next": self.scenarios[c["stage"] + 1]
                    if c["stage"] + 1 < len(self.scenarios)
                    else "the run's own game",
                }
                for c in passed
            ],  # fmt: skip
            "checks": self.checks,
            "check_s": round(self.seconds, 2),
            "summary": self.summary(),
        }

    def summary(self) -> str:
        """One line: how far the curriculum got."""
        passed = self.passed()
        line = f"curriculum: passed {len(passed)} of {len(self.scenarios)} stages"
        if passed:
            line += " (" + ", ".join(
                f"{c['scenario']}: {c['successes']}/{c['games']} at {c['timesteps']:,}"
                for c in passed
            ) + ")"  # fmt: skip
        if self.done:
            return line + f"; the run's own game from {passed[-1]['timesteps']:,} timesteps"
        stuck = [c["success_rate"] for c in self.checks if c["stage"] == self.stage]
        if not stuck:  # the last stage change came with the budget's end
            return line + f"; the budget ended before {self.scenario} was trained on"
        return line + (
            f"; {self.scenario} never reached {self.success:g} in {len(stuck)} checks (best "
            f"{max(stuck):.2f}), so it trained on it for the rest of the budget, never on "
            "the run's own game"
        )


def after_evaluation(curriculum: Curriculum, evaluator, learner, timesteps: int) -> dict:
    """The current stage's check after an evaluation (both trainers): its games count as
    evaluation time, so ``--time-budget`` buys the same training however often a stage
    is checked; a passed stage is one line on stderr."""
    started = time.perf_counter()
    record = curriculum.check(learner, timesteps)
    evaluator.seconds += time.perf_counter() - started
    if record["moved_on"]:
        following = curriculum.scenario or "the run's own game"
        print(
            f"sos-baselines: curriculum: passed {record['scenario']} "
            f"({record['successes']}/{record['games']} successes) at {timesteps:,} "
            f"timesteps; next: {following}",
            file=sys.stderr,
        )
    return record


def game_env(args, options: dict, schedule, curriculum, timesteps: int):
    """The env of the game played from ``timesteps`` on (both trainers): the curriculum's
    stage against its scenario's bot, or the run's own game against its schedule. A
    resumed run and a new stage draw their games afresh: match seeds from the run's seed
    plus ``timesteps``."""
    from sos_soccer_env.rl.sb3 import SharedTeamVecEnv

    if curriculum is not None and not curriculum.done:
        game, opponent, side = curriculum.options(), curriculum.opponent(), curriculum.side()
    else:
        game, opponent, side = options, schedule, args.side
    return SharedTeamVecEnv(
        args.num_matches, opponent=opponent, learner_side=side, seed=args.seed + timesteps,
        whistle=args.whistle, **game,
    )  # fmt: skip


def next_game_env(args, options: dict, schedule, curriculum, timesteps: int, previous):
    """``game_env`` after a stage change, with the run's games and env time so far."""
    env = game_env(args, options, schedule, curriculum, timesteps)
    env.games_played, env.step_seconds = previous.games_played, previous.step_seconds
    return env

"""Progress against fixed opponents: the baselines' evaluation games and curves.

Every ``--eval-every`` timesteps ``sos-baselines`` plays the learner (its mean
action) against each evaluation opponent on fixed seeds from both sides, with
the league's options (noise on, 1 m start jitter). These games are not trained
on. ``curves.jsonl`` gets one record per opponent and evaluation (win and
draw rates by goals, and by the paper's rule, the higher fitness, as
``fitness_win_rate``; the games won, drawn and lost by each rule, ``by_goals``
and ``by_fitness``; ``wall_s`` the run's wall time, ``train_s`` that less the
evaluations);
``plot_curves`` draws them; ``timings_summary`` says where a run's time went.
``curves.jsonl`` is rewritten atomically after each evaluation (``rl/files.py``).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from sos_soccer_env.rl.files import write_text
from sos_soccer_env.teams.threads import INFERENCE_THREADS

#: Match options of training and of the evaluation (the league's): seeds matter
#: through noise and jitter.
TRAIN_OPTIONS: dict[str, Any] = {"noise": True, "start_jitter": 1.0}

#: Seeds of the evaluation games: far from the training games' and the league's.
EVAL_FIRST_SEED = 900_000


class Evaluator:
    """Plays the learner against fixed opponents on fixed seeds, both sides, and keeps
    the curves (``curves.jsonl``) and the best model's score."""

    def __init__(self, out: Path, opponents: list[str], seeds: int, max_cycles: int,
                 keep_until: int | None = None, scenario: str | None = None,
                 side: str = "both"):  # fmt: skip
        from sos_soccer_env.study.league import parse_participant
        from sos_soccer_env.teams.policies import load_policy

        self.out = out
        self.opponents = [
            (name, load_policy(spec)) for name, spec in map(parse_participant, opponents)
        ]
        self.seeds = [EVAL_FIRST_SEED + i for i in range(seeds)]
        self.max_cycles = max_cycles
        #: A scenario's games instead of the league's (docs/academy.md), on ``side``.
        self.scenario = scenario
        self.sides = ("home", "away") if side == "both" else (side,)
        self.best = -1.0
        self.seconds = 0.0  # wall time of all evaluations
        self.path = out / "curves.jsonl"
        if keep_until is None:
            self.lines: list[str] = []
            write_text(self.path, "")
        else:  # a resumed run: its curves so far stay, those after the saved state go
            from sos_soccer_env.rl.resume import trim_curves

            self.lines = trim_curves(self.path, keep_until)

    def evaluate(self, learner, timesteps: int, wall_s: float) -> dict[str, dict]:
        """One evaluation: a record per opponent (also appended to ``curves.jsonl``)."""
        started = time.perf_counter()
        records = {
            name: {
                "timesteps": int(timesteps),
                "wall_s": round(wall_s, 1),
                # Training time: the wall time less the evaluations before this one.
                "train_s": round(wall_s - self.seconds, 1),
                **record,
            }
            # The run's own torch threads (--threads), set for its whole process.
            for name, record in against_opponents(
                learner, self.opponents, self.seeds, self.max_cycles, threads=None,
                scenario=self.scenario, sides=self.sides,
            ).items()
        }
        # The whole file again, atomically: a kill leaves the curves before or after.
        self.lines += [json.dumps(r) for r in records.values()]
        write_text(self.path, "".join(line + "\n" for line in self.lines))
        self.seconds += time.perf_counter() - started
        return records

    def training_seconds(self, wall_s: float) -> float:
        """Of ``wall_s`` since the run started, the time not spent in evaluations: what
        ``--time-budget`` counts, so a run's budget buys the same training however
        often it is evaluated."""
        return wall_s - self.seconds

    @staticmethod
    def score(records: dict[str, dict]) -> float:
        """Mean points over the opponents by the paper's rule, the league's default (a
        win by fitness 1, a draw half): what ``best_model`` maximizes."""
        return sum(
            r["fitness_win_rate"] + r["fitness_draw_rate"] / 2 for r in records.values()
        ) / len(records)


def against_opponents(
    team, opponents: list[tuple[str, Any]], seeds: list[int], max_cycles: int,
    threads: int | None = INFERENCE_THREADS, scenario: str | None = None,
    sides: tuple[str, ...] = ("home", "away"),
) -> dict[str, dict]:  # fmt: skip
    """``team`` against each (name, policy) of ``opponents`` on ``seeds`` from both sides
    with the evaluation's options: per opponent the games, win and draw rates by goals
    and by fitness (the paper's rule), goals for and against per game, W/D/L by each.
    The baselines' evaluations and ``sos-study``'s of evolved checkpoints are these
    games. ``threads``: torch's threads for them (``teams.threads``; None: the caller's).
    ``scenario``: that scenario's game instead (noise on, its own jitter and length),
    played from ``sides``; its ``success_rate`` is the win rate by goals (the learner
    leads when the episode ends)."""
    from sos_soccer_env.study.league import play_games

    if scenario is None:
        options = {"max_cycles": max_cycles, **TRAIN_OPTIONS}
    else:
        options = {"scenario": scenario, "noise": True}
    records = {}
    for name, opponent in opponents:
        games, mine = [], []
        for side in sides:
            games += [(team, opponent, s) if side == "home" else (opponent, team, s)
                      for s in seeds]  # fmt: skip
            mine += [0 if side == "home" else 1] * len(seeds)
        results = play_games(games, threads=threads, **options)
        wins = draws = fitness_wins = fitness_draws = goals_for = goals_against = 0
        for me, r in zip(mine, results):
            them = 1 - me
            gf, ga = r["score"][me], r["score"][them]
            wins += gf > ga
            draws += gf == ga
            fitness_wins += r["fitness"][me] > r["fitness"][them]
            fitness_draws += r["fitness"][me] == r["fitness"][them]
            goals_for += gf
            goals_against += ga
        n = len(results)
        records[name] = {
            "opponent": name,
            "games": n,
            "win_rate": wins / n,
            "draw_rate": draws / n,
            # The paper's rule (the league's default): the higher fitness wins.
            "fitness_win_rate": fitness_wins / n,
            "fitness_draw_rate": fitness_draws / n,
            "goals_for": goals_for / n,
            "goals_against": goals_against / n,
            "by_goals": {"won": wins, "drawn": draws, "lost": n - wins - draws},
            "by_fitness": {"won": fitness_wins, "drawn": fitness_draws,
                           "lost": n - fitness_wins - fitness_draws},
        }  # fmt: skip
        if scenario is not None:
            records[name]["success_rate"] = wins / n
    return records


def timings_summary(env_step: float, rollout: float, training: float, evaluation: float,
                    timesteps: int) -> dict[str, float]:  # fmt: skip
    """Where a run's wall time went: the env's steps (simulator and opponents), the rest
    of the rollouts (policy forwards, buffers), the updates, the evaluation games; and
    the training throughput in player-steps per second (rollouts plus updates)."""
    return {
        "env_step_s": round(env_step, 2),
        "policy_and_buffers_s": round(rollout - env_step, 2),
        "update_s": round(training - rollout, 2),
        "evaluation_s": round(evaluation, 2),
        "player_steps_per_s": round(timesteps / max(training, 1e-9)),
    }


def read_curves(path: str | Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]


def plot_curves(curves: list[dict[str, Any]], out: str | Path, title: str = "") -> Path:
    """Win rate against each evaluation opponent over timesteps (player-steps)."""
    from sos_soccer_env.media.plots import _pyplot, _save

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    for name in dict.fromkeys(r["opponent"] for r in curves):
        rows = [r for r in curves if r["opponent"] == name]
        steps = [r["timesteps"] for r in rows]
        # Solid: the paper's rule (higher fitness); dashed: more goals (older curves
        # have only the goals).
        line = ax.plot(steps, [r.get("fitness_win_rate", r["win_rate"]) for r in rows],
                       label=name)[0]  # fmt: skip
        ax.plot(steps, [r["win_rate"] for r in rows], ls="--", lw=0.8, color=line.get_color())
    ax.set_xlabel("player-steps trained")
    ax.set_ylabel("win rate, by fitness (solid) and goals (dashed)")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or "learner against fixed opponents")
    return _save(fig, out)

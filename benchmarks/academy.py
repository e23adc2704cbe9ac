"""The academy table (issue 40, item 4): each scenario's success rate on fresh games.

    .venv/bin/python benchmarks/academy.py --out runs/academy [--minutes 5] [--seeds 0 1 2]

For each academy scenario (docs/academy.md) it trains the GA (`sos-evolve train
--scenario S`), MAPPO and IPPO (`sos-baselines train --algo A --scenario S`) for
`--minutes` of training each at `--threads 2`, on each training seed, one run at a
time, then plays the kept team (`champion.json`, `best_model.*`) 100 fresh games of the
scenario against its bot, on the learner's side, noise on, seeds 50 000.. (no training
or evaluation game of the runs uses them). A success is the learner leading on goals
when the episode ends (the env's `success`). The scripted baselines are `chase` and
`positional` on the learner's side, on the same games. Prints the table (mean over the
training seeds with a 95% Student-t interval; a bot's with a 95% Wilson interval over
its games) and writes OUT/academy.json and OUT/academy.md.

Each cell is kept in OUT/cells/ once played, and a cut training resumes from its
checkpoint with the rest of its time budget (both trainers count it over sittings), so
the table can be made in sittings: 8 scenarios x 3 learners x 3 seeds x 5 minutes is 6 hours.
`--quick` (the test's mode) trains for a few seconds on one scenario and seed.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import subprocess
import sys
from pathlib import Path

from sos_soccer_env.envs.config import get_scenario, scenario_names
from sos_soccer_env.study.evolved_vs_rl import t_interval
from sos_soccer_env.study.league import load_team, play_games

# The installed trainer is found as benchmarks/ablation.py finds it.
_spec = importlib.util.spec_from_file_location("ablation", Path(__file__).parent / "ablation.py")
ablation = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ablation)

LEARNERS = ("ga", "mappo", "ippo")
SCRIPTED = ("chase", "positional")
FIRST_EVAL_SEED = 50_000


def sos_evolve() -> str:
    return ablation.sos_evolve("benchmarks/academy.py")


def train_command(learner: str, scenario: str, seed: int, run: Path, seconds: float,
                  quick: bool) -> list[str]:  # fmt: skip
    """The command that trains (or, once begun, resumes) one run for `seconds` of training."""
    if learner == "ga":
        if (run / "checkpoint.json").exists():
            # The budget is the sitting's flag, counted over the run's sittings.
            return [sos_evolve(), "train", "--resume", str(run), "--time-budget", str(seconds),
                    "--threads", "2", "--quiet"]  # fmt: skip
        # Generations without end: the time budget stops it.
        return [sos_evolve(), "train", "--scenario", scenario, "--seed", str(seed),
                "--generations", "100000000", "--time-budget", str(seconds),
                "--threads", "2", "--out", str(run), "--force", "--quiet"]  # fmt: skip
    baselines = [sys.executable, "-m", "sos_soccer_env.rl.baselines", "train"]
    if (run / "resume.json").exists():
        return [*baselines, "--resume", str(run), "--no-progress"]
    command = [*baselines, "--algo", learner, "--scenario", scenario, "--seed", str(seed),
               "--time-budget", str(seconds), "--threads", "2", "--out", str(run),
               "--no-progress"]  # fmt: skip
    if quick:  # a first evaluation of a few games: the test's seconds
        command += ["--eval-seeds", "1", "--num-matches", "8", "--hidden", "8"]
    return command


def kept_team(learner: str, run: Path) -> str:
    """The run's kept team as a team spec of the league."""
    if learner == "ga":
        return f"evolved:{run / 'champion.json'}"
    if learner == "mappo":
        return f"mappo:{run / 'best_model.pt'}"
    return f"ppo:{run / 'best_model.zip'}"


def learner_players(s: dict) -> int:
    """The learner's team size in scenario `s` (an evolved team is made for one)."""
    home = s["config"]["players_per_team"]
    away = s["config"].get("away_players_per_team") or home
    return home if s["learner"] == "home" else away


def successes(team: str, scenario: str, games: int) -> int:
    """Fresh games of `scenario` with `team` on its learner's side against its bot: how
    many the learner leads on goals at the end."""
    s = get_scenario(scenario)
    home = s["learner"] == "home"
    learner, bot = load_team(team, players=learner_players(s)), load_team(s["opponent"])
    seeds = range(FIRST_EVAL_SEED, FIRST_EVAL_SEED + games)
    played = [(learner, bot, k) if home else (bot, learner, k) for k in seeds]
    me = 0 if home else 1
    results = play_games(played, scenario=scenario, noise=True)
    return sum(r["score"][me] > r["score"][1 - me] for r in results)


def cell(out: Path, scenario: str, learner: str, seed: int | None, seconds: float,
         games: int, quick: bool) -> dict:  # fmt: skip
    """One cell of the table, played once and kept in OUT/cells/."""
    name = f"{scenario}-{learner}" + ("" if seed is None else f"-s{seed}")
    kept = out / "cells" / f"{name}.json"
    if kept.exists():
        return json.loads(kept.read_text())
    if learner in SCRIPTED:
        team = learner
    else:
        run = out / "runs" / name
        subprocess.run(train_command(learner, scenario, seed, run, seconds, quick),
                       check=True, stdout=subprocess.DEVNULL)  # fmt: skip
        team = kept_team(learner, run)
    won = successes(team, scenario, games)
    record = {"scenario": scenario, "learner": learner, "seed": seed, "team": team,
              "games": games, "successes": won, "success_rate": won / games}  # fmt: skip
    kept.parent.mkdir(parents=True, exist_ok=True)
    partial = kept.with_suffix(".tmp")
    partial.write_text(json.dumps(record, indent=1))
    os.replace(partial, kept)  # a kill leaves no half cell
    return record


def wilson(successes: int, games: int) -> tuple[float, float, float]:
    """The share and its 95% Wilson score interval."""
    if games == 0:
        return math.nan, math.nan, math.nan
    z, p = 1.96, successes / games
    centre = (p + z * z / (2 * games)) / (1 + z * z / games)
    half = z * math.sqrt(p * (1 - p) / games + z * z / (4 * games * games)) / (1 + z * z / games)
    return p, max(0.0, centre - half), min(1.0, centre + half)


def table(cells: list[dict]) -> str:
    def text(m, lo, hi):
        return f"{m:.2f} [{lo:.2f}, {hi:.2f}]"

    columns = [f"`{bot}`" for bot in SCRIPTED] + ["GA", "MAPPO", "IPPO"]
    lines = ["| scenario | " + " | ".join(columns) + " |", "|---" * (len(columns) + 1) + "|"]
    for scenario in dict.fromkeys(c["scenario"] for c in cells):
        row = [f"`{scenario}`"]
        for learner in (*SCRIPTED, *LEARNERS):
            mine = [c for c in cells if c["scenario"] == scenario and c["learner"] == learner]
            if not mine:
                row.append("")
            elif learner in SCRIPTED:
                row.append(text(*wilson(mine[0]["successes"], mine[0]["games"])))
            else:
                row.append(text(*t_interval([c["success_rate"] for c in mine])))
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("runs/academy"))
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2],
                        help="training seeds")  # fmt: skip
    parser.add_argument("--minutes", type=float, default=5.0,
                        help="training time of each run, in minutes")  # fmt: skip
    parser.add_argument("--games", type=int, default=100, help="fresh games a cell")
    parser.add_argument("--scenarios", nargs="+", default=None, choices=scenario_names(),
                        metavar="NAME", help="the scenarios (default: all eight)")  # fmt: skip
    parser.add_argument("--learners", nargs="*", default=list(LEARNERS), choices=LEARNERS,
                        help="the learners to train (none: the bots alone)")  # fmt: skip
    parser.add_argument("--quick", action="store_true",
                        help="one scenario, the first seed, a few seconds, 4 games")  # fmt: skip
    args = parser.parse_args(argv)
    if not (args.minutes > 0 and math.isfinite(args.minutes)):
        parser.error(f"--minutes must be a number > 0, got {args.minutes}")
    if args.games < 1:
        parser.error(f"--games must be an integer >= 1, got {args.games}")
    scenarios = args.scenarios or scenario_names()
    seeds, seconds, games = args.seeds, args.minutes * 60, args.games
    if args.quick:
        scenarios, seeds, seconds, games = scenarios[:1], seeds[:1], 2.0, 4
    cells = []
    for scenario in scenarios:
        for bot in SCRIPTED:
            cells.append(cell(args.out, scenario, bot, None, 0, games, args.quick))
        for learner in args.learners:
            for seed in seeds:
                c = cell(args.out, scenario, learner, seed, seconds, games, args.quick)
                cells.append(c)
                print(f"{scenario}, {learner}, seed {seed}: {c['successes']} of {c['games']}",
                      flush=True)  # fmt: skip
    markdown = table(cells)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "academy.json").write_text(json.dumps(cells, indent=1))
    (args.out / "academy.md").write_text(markdown + "\n")
    print(markdown)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""What each ingredient of `sos-evolve train --preset restarts` buys (issue 36, item 7).

    .venv/bin/python benchmarks/ablation.py --out runs/ablation [--seeds 2000 2001 2002]

Trains the preset and one variant per ingredient switched off alone, on each training
seed (a finished run is reused, a cut one resumed from its checkpoint and a missing
playoff played, so a killed sitting loses at most a checkpoint's work),
then plays every champion against chase, still and positional on the same held-out
games: seeds 50 000.. (never used by a training run), both sides, noise on, 1 m jitter.
Prints the table for docs/sos-evolve.md (mean over the training seeds with a 95%
Student-t interval) and writes OUT/ablation.json and OUT/ablation.md.
Runs the installed sos-evolve: $SOS_EVOLVE, else the one beside this Python, else the
one on PATH. `--quick` (the test's mode) trains 2 generations on one seed.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import tomllib

from sos_soccer_env.study.evolved_vs_rl import t_interval
from sos_soccer_env.study.league import LEAGUE_OPTIONS, load_team, play_games

# The restarts preset, and each of its ingredients switched off alone: the flags that
# undo it on top of the preset. Runs live in OUT/<preset>-v<k>-s<seed>, so a run of
# another preset's table is never taken for one of this one.
PRESET = "restarts"
VARIANTS = {
    "preset": [],
    "restarts (one start of 2 400 generations)": ["--restart-after", "0"],
    "the weakest matchup (ranked by the mean margin)": ["--opponent-score", "mean"],
    "islands (one population: no judging, no restarts)": (
        "--islands 1 --recolonize-interval 0 --restart-after 0".split()
    ),
    "mutation sigma 1 (the chase preset's 0.3)": ["--mutation-sigma", "0.3"],
    "games against still (chase alone)": ["--opponents", "chase"],
    # Appended, so the runs above keep their directories (v1-v5, then v6, v7).
    "the early check (restarts at 400 generations only)": ["--restart-early-margin", "-1e5"],
    "the playoff (champion.json: the last generation's)": ["--playoff-games", "0"],
}
# The preset's playoff (`playoff_games`): it changes no generation, so a run whose
# flags differ from the preset's only in it is the preset's run with another playoff.
PLAYOFF_GAMES = 80
BOTS = ["chase", "still", "positional"]
FIRST_EVAL_SEED = 50_000


def sos_evolve(script: str = "benchmarks/ablation.py") -> str:
    """$SOS_EVOLVE, else the one beside this Python, else the one on PATH; else `script`
    (the benchmark asking) exits saying how to get one."""
    beside_python = str(Path(sys.executable).parent)
    found = os.environ.get("SOS_EVOLVE") or shutil.which("sos-evolve", path=beside_python)
    found = found or shutil.which("sos-evolve")
    if not found:
        sys.exit(f"{script}: no sos-evolve: run the README's first command, or set SOS_EVOLVE")
    return found


def playoff_games(flags: list[str]) -> int:
    """The playoff a variant asks for: its --playoff-games, else the preset's."""
    if "--playoff-games" in flags:
        return int(flags[flags.index("--playoff-games") + 1])
    return PLAYOFF_GAMES


def finished(run: Path, playoff: int) -> bool:
    """The run did all the generations its config asks for, and the playoff asked for
    (champion.json is written at every checkpoint, so its presence alone says nothing;
    a run trained before the preset had a playoff has none)."""
    if not (run / "config.toml").exists() or not (run / "log.jsonl").exists():
        return False
    config = tomllib.loads((run / "config.toml").read_text())
    if config.get("playoff_games", 0) != playoff:
        return False
    if playoff and not (run / "playoff.json").exists():
        return False
    with open(run / "log.jsonl") as log:
        return sum(1 for _ in log) >= config["generations"]


def train(run: Path, flags: list[str], seed: int, generations: int | None,
          preset_run: Path) -> float:  # fmt: skip
    """Trains one run, resumes it from its checkpoint if a sitting was cut (or plays the
    playoff it asks for), or reuses it if it is finished; returns the CPU seconds this
    sitting spent on it. A variant that changes only the playoff starts from a copy of
    the preset's finished run (`preset_run`): the same generations."""
    playoff = playoff_games(flags)
    if finished(run, playoff):
        return 0.0
    only_playoff = flags and flags[0] == "--playoff-games" and len(flags) == 2
    if only_playoff and not (run / "checkpoint.json").exists():
        # Copied aside, then renamed: a kill mid-copy leaves no half run here.
        partial = run.with_name(run.name + ".copying")
        shutil.rmtree(partial, ignore_errors=True)
        shutil.copytree(preset_run, partial)
        shutil.rmtree(run, ignore_errors=True)
        os.replace(partial, run)
    if (run / "checkpoint.json").exists():
        command = [sos_evolve(), "train", "--resume", str(run), "--threads", "1", "--quiet",
                   "--playoff-games", str(playoff)]  # fmt: skip
    else:
        command = [sos_evolve(), "train", "--preset", PRESET, *flags, "--seed", str(seed),
                   "--out", str(run), "--force", "--threads", "1", "--quiet"]  # fmt: skip
        if generations is not None:
            command += ["--generations", str(generations)]
    before = os.times()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    after = os.times()
    return (after.children_user - before.children_user) + (
        after.children_system - before.children_system
    )


def evaluate(champion: Path, seeds: int, bots: list[str] = BOTS) -> dict:
    """The champion against each bot on seeds 50 000.., both sides: wins by the paper's
    rule (higher fitness), W-D-L by goals, and the goals."""
    team = load_team(f"evolved:{champion}")
    out = {}
    for bot in bots:
        opponent = load_team(bot)
        games = [(team, opponent, FIRST_EVAL_SEED + s) for s in range(seeds)]
        games += [(opponent, team, FIRST_EVAL_SEED + s) for s in range(seeds)]
        results = play_games(games, **LEAGUE_OPTIONS)
        row = {
            "games": len(games),
            "wins": 0,
            "by_goals": [0, 0, 0],
            "goals_for": 0,
            "goals_against": 0,
        }
        for g, result in enumerate(results):
            me = 0 if g < seeds else 1  # the champion's side
            fitness, score = result["fitness"], result["score"]
            row["wins"] += fitness[me] > fitness[1 - me]
            mine, theirs = score[me], score[1 - me]
            row["by_goals"][0 if mine > theirs else 1 if mine == theirs else 2] += 1
            row["goals_for"] += mine
            row["goals_against"] += theirs
        out[bot] = row
    return out


def passes(e: dict) -> bool:
    """Issue 36's bar: >= 60% against chase by the paper's rule, >= a goal a game against still."""
    return (
        e["chase"]["wins"] >= 0.6 * e["chase"]["games"]
        and e["still"]["goals_for"] >= e["still"]["games"]
    )


#: The columns of a table of held-out results, after the row's name (`cells`).
COLUMNS = ("seeds meeting the bar", "wins against chase", "goal wins against chase",
           "goals a game against still", "wins against positional",
           "goal difference a game against positional")  # fmt: skip


def cells(evals: list[dict]) -> list[str]:
    """A row of `COLUMNS` for the champions' held-out `evals` (one a training seed): how
    many meet the bar, then each mean with its 95% Student-t interval."""

    def cell(values, bounds=(0.0, 1.0), digits=2):
        m, lo, hi = t_interval(values, bounds)
        return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"

    def rate(bot, key):
        return [e[bot][key] / e[bot]["games"] for e in evals]

    return [
        f"{sum(passes(e) for e in evals)} of {len(evals)}",
        cell(rate("chase", "wins")),
        cell([e["chase"]["by_goals"][0] / e["chase"]["games"] for e in evals]),
        cell(rate("still", "goals_for"), bounds=(0.0, float("inf"))),
        cell(rate("positional", "wins")),
        cell([a - b for a, b in zip(rate("positional", "goals_for"),
                                    rate("positional", "goals_against"))],
             bounds=(-float("inf"), float("inf"))),
    ]  # fmt: skip


def table(results: dict) -> str:
    lines = [
        "| ingredient switched off | " + " | ".join(COLUMNS) + " |",
        "|---" * (len(COLUMNS) + 1) + "|",
    ]
    for name, runs in results.items():
        evals = [r["evaluation"] for r in runs.values()]
        if evals:
            row = [name if VARIANTS[name] else "nothing (the preset)", *cells(evals)]
            lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def progress(name: str, seed: int, evaluation: dict, start: float) -> str:
    """A row's line as it is played: its wins against chase and goals against still."""
    chase = evaluation["chase"]
    return (f"{name}, seed {seed}: {chase['wins']} of {chase['games']} against chase, "
            f"{evaluation['still']['goals_for']} goals against still "
            f"({time.perf_counter() - start:.0f} s)")  # fmt: skip


def write_results(out: Path, stem: str, results: dict, markdown: str) -> None:
    """OUT/STEM.json (every run's record) and OUT/STEM.md (the table), and the table."""
    (out / f"{stem}.json").write_text(json.dumps(results, indent=1))
    (out / f"{stem}.md").write_text(markdown + "\n")
    print(markdown)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("runs/ablation"))
    parser.add_argument(
        "--seeds", type=int, nargs="+", default=[2000, 2001, 2002], help="training seeds"
    )
    parser.add_argument(
        "--eval-seeds", type=int, default=20, help="held-out game seeds a side and bot"
    )
    parser.add_argument(
        "--quick", action="store_true", help="2 generations, the first seed, 2 game seeds"
    )
    args = parser.parse_args(argv)
    generations = 2 if args.quick else None
    seeds = args.seeds[:1] if args.quick else args.seeds
    eval_seeds = 2 if args.quick else args.eval_seeds
    args.out.mkdir(parents=True, exist_ok=True)
    results: dict = {}
    for v, (name, flags) in enumerate(VARIANTS.items()):
        results[name] = {}
        for seed in seeds:
            run = args.out / f"{PRESET}-v{v}-s{seed}"
            start = time.perf_counter()
            cpu = train(run, flags, seed, generations, args.out / f"{PRESET}-v0-s{seed}")
            evaluation = evaluate(run / "champion.json", eval_seeds)
            results[name][seed] = {"run": run.name, "flags": flags, "cpu_s": round(cpu, 1),
                                   "evaluation": evaluation}  # fmt: skip
            print(progress(name, seed, evaluation, start), flush=True)
    write_results(args.out, "ablation", results, table(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())

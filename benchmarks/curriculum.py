"""What a curriculum of academy scenarios buys on the full game (issue 40, item 3).

    .venv/bin/python benchmarks/curriculum.py --out runs/curriculum [--seeds 4 5 6]

Trains `sos-evolve train --preset chase --generations 700` (the README's first command
before issue 36: it beat chase on seed 3 and on few others) without a curriculum and
with each curriculum below, on each training seed (a finished run is reused, a cut one
resumed from its checkpoint), then plays every champion against chase, still and
positional on the held-out games of benchmarks/ablation.py: seeds 50 000.., both sides,
noise on, 1 m jitter. Prints the table for docs/sos-evolve.md (mean over the training
seeds with a 95% Student-t interval) and writes OUT/curriculum.json and OUT/curriculum.md.
Runs the installed sos-evolve, as benchmarks/ablation.py does. `--quick` (the test's
mode) trains 2 generations on one seed.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import subprocess
import sys
import time
from pathlib import Path

import tomllib

# The held-out games, the bar and the installed trainer are the ablation's.
_spec = importlib.util.spec_from_file_location("ablation", Path(__file__).parent / "ablation.py")
ablation = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ablation)

PRESET = ["--preset", "chase"]
GENERATIONS = 700
# Run directory name, what the table calls it, the flags on top of PRESET.
ARMS = {
    "none": ("no curriculum", []),
    "pen": ("penalty-empty-goal", ["--curriculum", "penalty-empty-goal"]),
    "pen-keeper": (
        "penalty-empty-goal, 1v1-keeper",
        ["--curriculum", "penalty-empty-goal,1v1-keeper"],
    ),
    "pen-keeper-p100": (
        "penalty-empty-goal, 1v1-keeper, 100 generations a stage at most",
        ["--curriculum", "penalty-empty-goal,1v1-keeper", "--curriculum-patience", "100"],
    ),
}


def finished(run: Path) -> bool:
    """The run did all the generations its config asks for."""
    if not (run / "config.toml").exists() or not (run / "log.jsonl").exists():
        return False
    config = tomllib.loads((run / "config.toml").read_text())
    with open(run / "log.jsonl") as log:
        return sum(1 for _ in log) >= config["generations"]


def train(run: Path, flags: list[str], seed: int, generations: int) -> None:
    """Trains one run, resumes it if a sitting was cut, or reuses it if it is finished."""
    if finished(run):
        return
    trainer = ablation.sos_evolve("benchmarks/curriculum.py")
    if (run / "checkpoint.json").exists():
        command = [trainer, "train", "--resume", str(run), "--threads", "1", "--quiet"]
    else:
        command = [trainer, "train", *PRESET, "--generations", str(generations),
                   *flags, "--seed", str(seed), "--out", str(run), "--force", "--threads", "1",
                   "--quiet"]  # fmt: skip
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)


def stages(run: Path) -> tuple[int, int | None]:
    """Scenarios passed (not left out of patience), and the generation the run's own game
    began at (None: never)."""
    config = tomllib.loads((run / "config.toml").read_text())
    scenarios = len(config.get("curriculum", {}).get("scenarios", []))
    passed, done, began = 0, 0, None if scenarios else 0
    with open(run / "log.jsonl") as log:
        for line in log:
            line = json.loads(line)
            done += bool(line.get("advanced"))
            passed += bool(line.get("advanced")) and not line.get("out_of_patience")
            if line.get("advanced") and done == scenarios:
                began = line["generation"] + 1
    return passed, began


def table(results: dict) -> str:
    columns = ("curriculum", *ablation.COLUMNS, "full game from generation")
    lines = ["| " + " | ".join(columns) + " |", "|---" * len(columns) + "|"]
    for arm, runs in results.items():
        if not runs:
            continue
        began = ", ".join("never" if r["full_game_from"] is None else str(r["full_game_from"])
                          for r in runs.values())  # fmt: skip
        row = [ARMS[arm][0], *ablation.cells([r["evaluation"] for r in runs.values()]), began]
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("runs/curriculum"))
    parser.add_argument("--seeds", type=int, nargs="+", default=[4, 5, 6], help="training seeds")
    parser.add_argument(
        "--eval-seeds", type=int, default=20, help="held-out game seeds a side and bot"
    )
    parser.add_argument(
        "--quick", action="store_true", help="2 generations, the first seed, 2 game seeds"
    )
    args = parser.parse_args(argv)
    generations = 2 if args.quick else GENERATIONS
    seeds = args.seeds[:1] if args.quick else args.seeds
    eval_seeds = 2 if args.quick else args.eval_seeds
    args.out.mkdir(parents=True, exist_ok=True)
    results: dict = {}
    for arm, (name, flags) in ARMS.items():
        results[arm] = {}
        for seed in seeds:
            run = args.out / f"{arm}-s{seed}"
            start = time.perf_counter()
            train(run, flags, seed, generations)
            evaluation = ablation.evaluate(run / "champion.json", eval_seeds)
            passed, began = stages(run)
            results[arm][seed] = {"run": run.name, "flags": flags, "scenarios_passed": passed,
                                  "full_game_from": began, "evaluation": evaluation}  # fmt: skip
            print(ablation.progress(name, seed, evaluation, start), flush=True)
    ablation.write_results(args.out, "curriculum", results, table(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The GA, CMA-ES and OpenAI-ES at equal games: the champion's win rate against
the bot ladder over the selection games played (docs/sos-evolve.md, "Beyond the GA").

    .venv/bin/python docs/strategies_figures.py [RUN_ROOT] [--out DIR]

RUN_ROOT holds the runs of `bash benchmarks/strategies.sh RUN_ROOT`
(STRATEGY-seedN/log.jsonl); their benchmark records are compacted into
DIR/curves.json. Without RUN_ROOT the figure is redrawn from the committed
docs/strategies/curves.json. Writes DIR/strategies-ladder.png (DIR: default
runs/strategies-figures; the committed copies are docs/images/strategies-ladder.png
and docs/strategies/curves.json) and prints the table of docs/sos-evolve.md as
Markdown.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DOCS = Path(__file__).resolve().parent
CURVES = DOCS / "strategies" / "curves.json"
STRATEGIES = ["ga", "cmaes", "openai-es"]
LABEL = {"ga": "GA (paper)", "cmaes": "CMA-ES", "openai-es": "OpenAI-ES"}
COLOR = {"ga": "tab:blue", "cmaes": "tab:orange", "openai-es": "tab:green"}


def compact(root: Path) -> dict:
    """{strategy: {seed: [[games_total, ladder win rate, {bot: win rate},
    {bot: goal win rate}], ...]}}: win rates by the paper's rule (higher fitness), and the
    share of games won on goals."""
    curves: dict = {}
    for run in sorted(root.glob("*-seed*")):
        strategy, seed = run.name.rsplit("-seed", 1)
        points = []
        for line in (run / "log.jsonl").read_text().splitlines():
            row = json.loads(line)
            bench = row.get("benchmark")
            if not bench:
                continue
            rates = {bot: round(r["win_rate"], 4) for bot, r in sorted(bench.items())}
            ladder = round(sum(rates.values()) / len(rates), 4)
            by_goals = {
                bot: round(r["goal_wins"] / r["games"], 4) for bot, r in sorted(bench.items())
            }
            points.append([row["games_total"], ladder, rates, by_goals])
        if points:  # a run benchmarks its champion every 10 generations
            curves.setdefault(strategy, {})[seed] = points
    return curves


def figure(curves: dict, path: Path) -> None:
    fig, (ax, chase) = plt.subplots(1, 2, figsize=(11, 4), sharex=True)
    for strategy in STRATEGIES:
        runs = curves.get(strategy, {})
        for axis, value in ((ax, lambda p: p[1]), (chase, lambda p: p[2]["chase"])):
            for points in runs.values():
                axis.plot(
                    [p[0] for p in points], [value(p) for p in points],
                    color=COLOR[strategy], alpha=0.25, linewidth=1,
                )  # fmt: skip
            if runs:
                length = min(len(p) for p in runs.values())
                first = next(iter(runs.values()))
                xs = [first[i][0] for i in range(length)]
                ys = [statistics.mean(value(p[i]) for p in runs.values()) for i in range(length)]
                axis.plot(xs, ys, color=COLOR[strategy], linewidth=2.2,
                          label=f"{LABEL[strategy]} (mean of {len(runs)} seeds)")  # fmt: skip
    ax.set_title("champion against the bot ladder (5 bots, 20 games each)")
    ax.set_ylabel("win rate, mean over the ladder")
    chase.set_title("champion against chase (20 games)")
    chase.set_ylabel("win rate")
    for axis in (ax, chase):
        axis.set_xlabel("selection games played")
        axis.set_ylim(-0.02, 1.02)
        axis.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


def table(curves: dict) -> None:
    """Mean (min-max over seeds) of the last benchmark and of the last 5."""
    print("| strategy | games | ladder, last | ladder, mean of the last 5 | chase, last "
          "| chase won on goals, last |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for strategy in STRATEGIES:
        runs = list(curves.get(strategy, {}).values())
        if not runs:
            continue
        last = [p[-1][1] for p in runs]
        tail = [statistics.mean(q[1] for q in p[-5:]) for p in runs]
        chase = [p[-1][2]["chase"] for p in runs]
        # Curves compacted before the benchmark counted goals have no 4th entry.
        goals = [p[-1][3]["chase"] for p in runs if len(p[-1]) > 3]

        def cell(v: list[float]) -> str:
            return f"{statistics.mean(v):.2f} ({min(v):.2f}-{max(v):.2f})"

        games = runs[0][-1][0]
        by_goals = cell(goals) if len(goals) == len(runs) else "not recorded"
        print(f"| {LABEL[strategy]} | {games} | {cell(last)} | {cell(tail)} | {cell(chase)} "
              f"| {by_goals} |")  # fmt: skip


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_root", nargs="?", type=Path, help="the runs of strategies.sh")
    parser.add_argument("--out", type=Path, default=Path("runs/strategies-figures"),
                        help="where curves.json and strategies-ladder.png go")  # fmt: skip
    args = parser.parse_args(argv)
    if args.run_root is not None:
        curves = compact(args.run_root)
        if not curves:
            parser.error(f"no benchmark records in {args.run_root}/*-seed*/log.jsonl")
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "curves.json").write_text(json.dumps(curves, separators=(",", ":")) + "\n")
        print(f"wrote {args.out / 'curves.json'}")
    else:
        curves = json.loads(CURVES.read_text())
    figure(curves, args.out / "strategies-ladder.png")
    table(curves)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

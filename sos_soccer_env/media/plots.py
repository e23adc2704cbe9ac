"""Training plots of an ``sos-evolve`` run (PNG, matplotlib).

From a run directory (``sos-evolve train --out RUN_DIR``):

- ``tournament.png``: the hall-of-fame round robin, wins of each champion
  against its generation (the paper's progress measure). Reads
  ``RUN_DIR/tournament.json``, written by ``sos-evolve tournament RUN_DIR``
  (or pass another file with ``--tournament``).
- ``guidelines.png``: the champion's guideline counts per game over the
  generations (coverage, near the ball, kicks, ball towards goal, goals): the
  paper's achievements emerging one after another. Reads ``RUN_DIR/log.jsonl``.
- ``benchmark.png``: the champion's win rate and goals per game against each
  opponent of the fixed benchmark (the bot ladder, both sides, fixed seeds,
  noise on) every k generations: progress that does not depend on the run's
  own population; a dashed line marks each restart. Reads the ``benchmark``
  records of ``RUN_DIR/log.jsonl``.
- ``games.png``: games per generation of the Swiss system against a round
  robin over population sizes (the paper's Figure 5), with the run's own
  population marked, and the run's cumulative games against the round-robin
  equivalent.

Command line: ``python -m sos_soccer_env.media.plots RUN_DIR --out DIR``.
Needs the optional extra ``pip install '.[plots]' in the sos-soccer checkout``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

#: Guidelines in the paper's order (lowest weight first), with labels and a
#: per-game maximum where one exists (default config: 12 x 64, 15, 10 kicks, 30).
GUIDELINES = (
    ("coverage", "field coverage (checkpoints)"),
    ("near_ball", "near the ball (samples)"),
    ("counted_kicks", "kicks (counted)"),
    ("ball_towards_goal", "ball towards goal (samples)"),
    ("goals", "goals"),
)


def _pyplot():
    try:
        import matplotlib
    except ImportError as e:
        raise ImportError(
            "training plots need matplotlib: pip install '.[plots]' in the sos-soccer checkout "
            "(or pip install matplotlib)"
        ) from e
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


# -- reading a run ------------------------------------------------------------------


def read_log(run_dir: str | Path) -> list[dict[str, Any]]:
    """The generations of ``RUN_DIR/log.jsonl``, in order; clear errors for bad lines."""
    path = Path(run_dir) / "log.jsonl"
    if not path.exists():
        raise FileNotFoundError(
            f"{path} does not exist: is {run_dir} a run directory of `sos-evolve train`?"
        )
    lines = []
    texts = path.read_text().splitlines()
    for k, text in enumerate(texts, start=1):
        if not text.strip():
            continue
        try:
            line = json.loads(text)
        except json.JSONDecodeError as e:
            # The last line may be cut short by a run that is still writing.
            if k == len(texts):
                break
            raise ValueError(f"{path} line {k} is not JSON: {e}") from None
        if not isinstance(line, dict) or "generation" not in line:
            raise ValueError(f"{path} line {k} has no `generation` field")
        lines.append(line)
    return lines


def read_tournament(source: str | Path | dict) -> dict[str, Any]:
    """A ``sos-evolve tournament --json`` report (a dict or its file)."""
    if isinstance(source, dict):
        report = source
        where = "the tournament report"
    else:
        path = Path(source)
        if path.is_dir():
            path = path / "tournament.json"
        if not path.exists():
            raise FileNotFoundError(
                f"{path} does not exist: run `sos-evolve tournament {path.parent}` first"
            )
        try:
            report = json.loads(path.read_text())
        except json.JSONDecodeError as e:
            raise ValueError(f"{path} is not JSON: {e}") from None
        where = str(path)
    rows = report.get("standings") if isinstance(report, dict) else None
    if not isinstance(rows, list) or not rows:
        raise ValueError(f"{where} has no `standings` list of champions")
    return report


def swiss_games(n: int) -> int:
    """Games of a Swiss-system ranking of n: ceil(log2 n) rounds of floor(n/2) (SPEC 7)."""
    return math.ceil(math.log2(n)) * (n // 2) if n >= 2 else 0


def round_robin_games(n: int) -> int:
    return n * (n - 1) // 2


def population_of(log: list[dict[str, Any]]) -> int | None:
    """The run's population size, from the round-robin games of its first generation."""
    if not log or "round_robin_games_total" not in log[0]:
        return None
    rr = log[0]["round_robin_games_total"]
    n = round((1 + math.sqrt(1 + 8 * rr)) / 2)
    return n if round_robin_games(n) == rr else None


# -- the plots --------------------------------------------------------------------------


def plot_tournament(tournament: str | Path | dict, out: str | Path) -> Path:
    """Wins (and draws) of each hall-of-fame champion in their round robin, by generation."""
    plt = _pyplot()
    report = read_tournament(tournament)
    rows = [r for r in report["standings"] if r.get("generation") is not None]
    if not rows:
        raise ValueError("no champion in the tournament report has a `generation`")
    rows.sort(key=lambda r: r["generation"])
    gens = [r["generation"] for r in rows]
    wins = [r.get("wins", 0) for r in rows]
    draws = [r.get("draws", 0) for r in rows]
    games = [r.get("wins", 0) + r.get("draws", 0) + r.get("losses", 0) for r in rows]
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
    width = max(1.0, 0.7 * (min(b - a for a, b in zip(gens, gens[1:])) if len(gens) > 1 else 1))
    ax.bar(gens, wins, width=width, color="#2b7bba", label="wins")
    ax.bar(gens, draws, width=width, bottom=wins, color="#9ecae1", label="draws")
    if games and max(games) > 0:
        ax.axhline(max(games), color="#999999", lw=0.8, ls="--", label=f"games each ({max(games)})")
    ax.set_xlabel("generation of the champion")
    ax.set_ylabel("games won in the hall-of-fame round robin")
    ax.set_title(
        f"Progress: round robin of {len(rows)} hall-of-fame champions "
        f"({report.get('games', '?')} games)"
    )
    ax.legend(loc="upper left", frameon=False)
    ax.grid(axis="y", alpha=0.3)
    return _save(fig, out)


def plot_guidelines(log: list[dict[str, Any]] | str | Path, out: str | Path) -> Path:
    """The champion's guideline counts per game over the generations, one panel each."""
    plt = _pyplot()
    if not isinstance(log, list):
        log = read_log(log)
    rows = [line for line in log if isinstance(line.get("champion"), dict)]
    rows = [r for r in rows if isinstance(r["champion"].get("counts"), dict)]
    if not rows:
        raise ValueError("the log has no `champion.counts`: nothing to plot")
    gens = [r["generation"] for r in rows]
    fig, axes = plt.subplots(len(GUIDELINES), 1, figsize=(8, 8.5), dpi=110, sharex=True)
    colors = ("#4daf4a", "#377eb8", "#ff7f00", "#984ea3", "#e41a1c")
    for ax, (key, label), color in zip(axes, GUIDELINES, colors):
        per_game = []
        for r in rows:
            c, g = r["champion"]["counts"], max(1, r["champion"].get("games", 1))
            per_game.append(c.get(key, float("nan")) / g)
        ax.plot(gens, per_game, color=color, lw=0.8, alpha=0.45)
        k = max(1, len(per_game) // 25)
        if k > 1:  # a moving average shows the trend through the noise of 5 games a generation
            smooth = [
                sum(per_game[max(0, i - k + 1) : i + 1]) / len(per_game[max(0, i - k + 1) : i + 1])
                for i in range(len(per_game))
            ]
            ax.plot(gens, smooth, color=color, lw=1.8)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
    axes[-1].set_xlabel("generation")
    axes[0].set_title("The champion's guidelines per game (the paper's achievements, in order)")
    fig.align_ylabels(axes)
    return _save(fig, out)


def plot_games(
    log: list[dict[str, Any]] | str | Path | None,
    out: str | Path,
    max_population: int = 100,
) -> Path:
    """Figure 5: games per generation, Swiss system against round robin, over population
    sizes; with a log, also the run's cumulative games against the round-robin equivalent."""
    plt = _pyplot()
    if log is not None and not isinstance(log, list):
        log = read_log(log)
    with_run = bool(log) and all("games_total" in r for r in log)
    fig, axes = plt.subplots(1, 2 if with_run else 1, figsize=(11 if with_run else 6, 4.5), dpi=110)
    ax = axes[0] if with_run else axes
    ns = list(range(2, max_population + 1))
    ax.plot(ns, [round_robin_games(n) for n in ns], color="#e41a1c", label="round robin n(n-1)/2")
    ax.plot(
        ns, [swiss_games(n) for n in ns], color="#377eb8", label="Swiss ceil(log2 n) floor(n/2)"
    )
    n = population_of(log) if log else None
    if n is not None:
        ax.plot([n, n], [swiss_games(n), round_robin_games(n)], "ko", ms=4)
        ax.annotate(
            f"this run: n = {n}\n{swiss_games(n)} vs {round_robin_games(n)} games",
            (n, round_robin_games(n)),
            textcoords="offset points",
            xytext=(8, 4),
            fontsize=8,
        )
    notes = [
        f"n = {m}: {swiss_games(m)} vs {round_robin_games(m)} games, "
        f"{100 * (1 - swiss_games(m) / round_robin_games(m)):.1f}% fewer"
        for m in (20, 50)
        if m <= max_population
    ]
    if notes:
        ax.text(
            0.98,
            0.03,
            "\n".join(notes),
            transform=ax.transAxes,
            ha="right",
            va="bottom",
            fontsize=8,
            color="#333333",
        )
    ax.set_yscale("log")
    ax.set_xlabel("population size n")
    ax.set_ylabel("games per generation")
    ax.set_title("Games to rank one generation")
    ax.legend(frameon=False, fontsize=8)
    ax.grid(alpha=0.3)
    if with_run:
        ax2 = axes[1]
        gens = [r["generation"] for r in log]
        ax2.plot(
            gens,
            [r["round_robin_games_total"] for r in log],
            color="#e41a1c",
            label="round robin (equivalent)",
        )
        ax2.plot(gens, [r["games_total"] for r in log], color="#377eb8", label="played (this run)")
        last = log[-1]
        saving = 1 - last["games_total"] / max(1, last["round_robin_games_total"])
        ax2.set_title(
            f"This run: {last['games_total']} games, {100 * saving:.1f}% fewer than round robin"
        )
        ax2.set_xlabel("generation")
        ax2.set_ylabel("games so far")
        ax2.legend(frameon=False, fontsize=8)
        ax2.grid(alpha=0.3)
    return _save(fig, out)


def plot_benchmark(log: list[dict[str, Any]] | str | Path, out: str | Path) -> Path:
    """The champion's record against each benchmark opponent over the generations."""
    plt = _pyplot()
    if not isinstance(log, list):
        log = read_log(log)
    rows = [line for line in log if isinstance(line.get("benchmark"), dict) and line["benchmark"]]
    if not rows:
        raise ValueError("the log has no `benchmark` records (benchmark.every = 0?)")
    opponents = sorted({name for r in rows for name in r["benchmark"]})
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8, 6.5), dpi=110, sharex=True)
    for name in opponents:
        points = [
            (r["generation"] + 1, r["benchmark"][name]) for r in rows if name in r["benchmark"]
        ]
        gens = [g for g, _ in points]
        ax.plot(gens, [100 * b["win_rate"] for _, b in points], marker=".", label=name)
        games = [max(1, b["games"]) for _, b in points]
        diff = [(b["goals_for"] - b["goals_against"]) / n for (_, b), n in zip(points, games)]
        ax2.plot(gens, diff, marker=".", label=name)
    # A restart (`ga.restart_after`): the population after this generation is fresh.
    # (One decided on the last generation bred a start that never ran.)
    last = max(line["generation"] for line in log)
    restarts = [line["generation"] + 1 for line in log if line.get("restarted")]
    restarts = [g for g in restarts if g <= last]
    for g in restarts:
        for axis in (ax, ax2):
            axis.axvline(g, color="#777777", ls="--", lw=0.9)
    if restarts:
        ax.text(restarts[-1], 101, " restart", fontsize=7, color="#555555", va="top")
    # A rung of `opponents.ladder`: the next generation meets one more bot.
    opponents_at = {line["generation"]: line.get("opponents") or [] for line in log}
    for line in log:
        g = line["generation"] + 1
        if line.get("climbed") and g <= last:
            for axis in (ax, ax2):
                axis.axvline(g, color="#2a7f2a", ls=":", lw=1.1)
            joined = opponents_at.get(g, [])
            label = f" + {joined[-1]}" if joined else " next rung"
            ax.text(g, 95, label, fontsize=7, color="#2a7f2a", va="top")
    ax.set_ylabel("champion's win rate (%)")
    ax.set_ylim(-3, 103)
    ax.set_title("Progress against fixed opponents (both sides, fixed seeds, noise on)")
    ax.legend(frameon=False, fontsize=8, ncol=len(opponents))
    ax.grid(alpha=0.3)
    ax2.axhline(0, color="#999999", lw=0.8)
    ax2.set_xlabel("generations ranked")
    ax2.set_ylabel("goal difference per game")
    ax2.grid(alpha=0.3)
    return _save(fig, out)


def plot_run(
    run_dir: str | Path, out_dir: str | Path | None = None, tournament: str | Path | None = None
) -> dict[str, Path | str]:
    """All plots of a run into ``out_dir`` (default RUN_DIR/plots). Returns, per plot,
    its path or why it was skipped (a plot whose data is missing is skipped, not fatal)."""
    run_dir = Path(run_dir)
    out_dir = Path(out_dir) if out_dir is not None else run_dir / "plots"
    out_dir.mkdir(parents=True, exist_ok=True)
    done: dict[str, Path | str] = {}
    try:
        log: list[dict[str, Any]] | None = read_log(run_dir)
    except (OSError, ValueError) as e:
        log = None
        done["guidelines"] = f"skipped: {e}"
    tsource = tournament if tournament is not None else run_dir / "tournament.json"
    try:
        done["tournament"] = plot_tournament(tsource, out_dir / "tournament.png")
    except (OSError, ValueError) as e:
        done["tournament"] = f"skipped: {e}"
    if log is not None:
        try:
            done["guidelines"] = plot_guidelines(log, out_dir / "guidelines.png")
        except ValueError as e:
            done["guidelines"] = f"skipped: {e}"
        try:
            done["benchmark"] = plot_benchmark(log, out_dir / "benchmark.png")
        except ValueError as e:
            done["benchmark"] = f"skipped: {e}"
    done["games"] = plot_games(log, out_dir / "games.png")
    return done


def _save(fig, out: str | Path) -> Path:
    out = Path(out)
    fig.tight_layout()
    tmp = out.with_name(f".{out.stem}.tmp{out.suffix}")
    fig.savefig(tmp)
    tmp.replace(out)
    fig.clf()
    import matplotlib.pyplot as plt

    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m sos_soccer_env.media.plots",
        description="Training plots (PNG) of an sos-evolve run directory.",
    )
    p.add_argument("run_dir", help="the run directory of `sos-evolve train`")
    p.add_argument("--out", default=None, help="folder for the PNGs (default RUN_DIR/plots)")
    p.add_argument(
        "--tournament",
        default=None,
        help="report of `sos-evolve tournament RUN_DIR --json` (default RUN_DIR/tournament.json)",
    )
    a = p.parse_args(argv)
    if not Path(a.run_dir).is_dir():
        print(
            f"error: {a.run_dir} is not a directory (a run directory of sos-evolve train)",
            file=sys.stderr,
        )
        return 2
    try:
        done = plot_run(a.run_dir, a.out, a.tournament)
    except (ImportError, OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    for name, what in done.items():
        if isinstance(what, Path):
            print(f"{name}: wrote {what}")
        else:
            print(f"{name}: {what}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

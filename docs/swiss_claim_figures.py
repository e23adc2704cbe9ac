"""Figures and tables of docs/swiss-claim.md from the experiment's result files.

    .venv/bin/python docs/swiss_claim_figures.py [--images DIR] [RESULTS_DIR ...]
    .venv/bin/python docs/swiss_claim_figures.py --import OUT_DIR RESULTS_DIR

Each RESULTS_DIR (default: docs/swiss-claim/pop{20,50}-{noisy,noiseless}) holds
the experiment.toml, summary.json, accuracy.json and outcome.json that
`sos-evolve experiment CONFIG` writes into its out_dir. Writes
swiss-claim-*.png (default into runs/figures; the committed copies are in
docs/images) and prints the report's tables
as Markdown. `--import` copies those files from an experiment's out_dir,
compacted (no indentation, floats to 4 decimals, without the per-generation
champion log of each curve, which stays in the runs' log.jsonl), into RESULTS_DIR.

Statistics. The unit of replication is the seed: a seed fixes the initial
population that every arm starts from, and each arm's run from it is one
independent replicate. Every figure is first averaged within a seed, then
given as the mean over seeds with a 95% Student-t interval over the seed
means (for this balanced design the interval of the mixed model with a
random seed effect; with 5 seeds a percentile bootstrap would have only 126
distinct resamples and cover less than it claims). Accuracy: a seed's
value averages its saved populations of every arm and every tournament seed
(a "case" is one population and tournament seed). Differences between two
designs are paired twice: within each case, then by seed. A tau-b that is
undefined (a ranking that ties every player) drops its case from that
design and from the differences it is in; the tables count such cases.
Outcome: a champion per arm and seed; all champions of a cell play one
cross-tournament, so a seed's scores are against the same field.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
from pathlib import Path

import matplotlib
import matplotlib.ticker
import numpy as np

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11: pytest's own TOML reader
    import tomli as tomllib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DOCS = Path(__file__).resolve().parent
ARMS = ["swiss", "round-robin", "random-pairing", "trueskill"]
COLORS = {
    "swiss": "tab:blue",
    "round-robin": "tab:orange",
    "random-pairing": "tab:green",
    "trueskill": "tab:red",
}
LABEL = {
    "swiss": "Swiss",
    "round-robin": "round robin",
    "random-pairing": "random pairing",
    "trueskill": "TrueSkill pairing",
}
ROUND_METHODS = ["swiss", "random-pairing", "trueskill"]
METRICS = [
    ("tau_b", "tau-b"),
    ("champion_agrees", "champion agrees"),
    ("elite_overlap", "elite overlap"),
    ("champion_reference_place", "champion's reference place"),
]
#: Two-sided 95% Student-t quantiles by degrees of freedom (1.96 beyond 30).
T_975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
         2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
         2.060, 2.056, 2.052, 2.048, 2.045, 2.042]  # fmt: skip


def swiss_rounds(n: int) -> int:
    return 0 if n < 2 else math.ceil(math.log2(n))


def swiss_games(n: int) -> int:
    """ceil(log2 n) rounds of floor(n/2) games (SPEC 7)."""
    return swiss_rounds(n) * (n // 2)


def round_robin_games(n: int) -> int:
    return n * (n - 1) // 2


def interval(values: list[float], bounds=(-math.inf, math.inf)) -> tuple[float, float, float]:
    """Mean of the seed values and its 95% Student-t interval, cut to the range the
    quantity can take (a t interval of few seeds near a bound would cross it)."""
    x = np.asarray(values, dtype=float)
    if len(x) == 0:
        return (math.nan, math.nan, math.nan)
    if len(x) == 1:
        return (float(x[0]), math.nan, math.nan)
    t = T_975[len(x) - 2] if len(x) - 1 <= len(T_975) else 1.96
    half = t * x.std(ddof=1) / math.sqrt(len(x))
    lo, hi = max(bounds[0], x.mean() - half), min(bounds[1], x.mean() + half)
    return (float(x.mean()), float(lo), float(hi))


def fmt_ci(ci: tuple[float, float, float], digits: int = 3) -> str:
    m, lo, hi = ci
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


class Cell:
    """One experiment: a population size and a game (noisy or noiseless)."""

    def __init__(self, d: Path):
        self.dir = d
        self.config = tomllib.loads((d / "experiment.toml").read_text())
        self.summary = json.loads((d / "summary.json").read_text())
        self.accuracy = json.loads((d / "accuracy.json").read_text())
        self.outcome = json.loads((d / "outcome.json").read_text())
        self.n = self.config["population"]
        self.noisy = bool(self.config.get("match", {}).get("noise", False))
        self.game = "noisy" if self.noisy else "noiseless"
        self.seeds = sorted(self.config["seeds"])
        self.label = f"population {self.n}, {self.game} game"

    # Accuracy -------------------------------------------------------------

    def cases(self, method: str, rounds: int | None, metric: str) -> dict[tuple, tuple]:
        """(population file, trial) -> (seed, value) of (method, rounds); undefined left out."""
        out = {}
        for p in self.accuracy["populations"]:
            for t_i, t in enumerate(p["trials"]):
                for m in t["measured"]:
                    if m["method"] == method and m["rounds"] == rounds and m[metric] is not None:
                        out[(p["file"], t_i)] = (p["run_seed"], float(m[metric]))
        return out

    def case_count(self) -> int:
        return sum(len(p["trials"]) for p in self.accuracy["populations"])

    def by_seed(self, cases: dict[tuple, tuple]) -> list[float]:
        """Seed means of case values, checking that every seed of the cell is there."""
        values: dict[int, list[float]] = {}
        for seed, v in cases.values():
            values.setdefault(seed, []).append(v)
        missing = sorted(set(self.seeds) - set(values))
        if missing:
            raise ValueError(f"{self.dir}: no defined value for seeds {missing}")
        return [float(np.mean(values[s])) for s in sorted(values)]

    def costs(self) -> list[tuple[str, int | None, int]]:
        """(method, rounds, games) of every measured ranking, in file order."""
        seen: list[tuple[str, int | None, int]] = []
        for m in self.accuracy["populations"][0]["trials"][0]["measured"]:
            seen.append((m["method"], m["rounds"], m["games"]))
        return seen

    def full(self) -> list[tuple[str, int | None, int]]:
        r = swiss_rounds(self.n)
        return [c for c in self.costs() if c[1] is None or c[1] == r]

    def bounds(self, metric: str) -> tuple[float, float]:
        if metric.startswith("tau"):
            return (-1.0, 1.0)
        if metric == "champion_reference_place":
            return (0.0, self.n - 1.0)
        return (0.0, 1.0)

    def accuracy_ci(self, method: str, rounds: int | None, metric: str):
        return interval(self.by_seed(self.cases(method, rounds, metric)), self.bounds(metric))

    def undefined(self, method: str, rounds: int | None, metric: str) -> int:
        return self.case_count() - len(self.cases(method, rounds, metric))

    def accuracy_difference(self, a: tuple[str, int | None], b: tuple[str, int | None], metric):
        """a minus b, paired within each case, then by seed."""
        x, y = self.cases(*a, metric), self.cases(*b, metric)
        both = {k: (x[k][0], x[k][1] - y[k][1]) for k in x if k in y}
        lo, hi = self.bounds(metric)
        return interval(self.by_seed(both), (lo - hi, hi - lo))

    def populations_measured(self) -> tuple[int, int]:
        pops = self.accuracy["populations"]
        return len(pops), len(pops[0]["trials"]) if pops else 0

    # Outcome --------------------------------------------------------------

    def entrant_scores(self, key: str, arm: str) -> dict[int, float]:
        scores = {
            e["seed"]: e["score"] for e in self.outcome[key]["entrants"] if e["ranking"] == arm
        }
        if scores and set(scores) != set(self.seeds):
            raise ValueError(f"{self.dir}: {arm} lacks champions of seeds "
                             f"{sorted(set(self.seeds) - set(scores))}")  # fmt: skip
        return scores

    def unreached(self, key: str) -> list[str]:
        """Equal-games entrants whose run ended before the comparison point."""
        return [f"{e['ranking']} seed {e['seed']}" for e in self.outcome[key]["entrants"]
                if not e.get("reached", True)]  # fmt: skip

    def outcome_ci(self, key: str, arm: str):
        return interval(list(self.entrant_scores(key, arm).values()), (0.0, 1.0))

    def outcome_difference(self, key: str, a: str, b: str):
        x, y = self.entrant_scores(key, a), self.entrant_scores(key, b)
        return interval([x[s] - y[s] for s in sorted(x)], (-1.0, 1.0))


def figure_5(images: Path) -> None:
    """The paper's Figure 5: games per generation, full tournament against Swiss system."""
    ns = list(range(2, 101))
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(ns, [round_robin_games(n) for n in ns], label="full tournament n(n-1)/2")
    ax.step(
        ns, [swiss_games(n) for n in ns], where="post", label="Swiss system ceil(log2 n) floor(n/2)"
    )
    for n in (20, 50):
        ax.annotate(
            f"n={n}: {round_robin_games(n)} vs {swiss_games(n)}",
            (n, round_robin_games(n)),
            textcoords="offset points",
            xytext=(-90, 10),
            fontsize=8,
        )
    ax.set_xlabel("population size n")
    ax.set_ylabel("games per generation")
    ax.set_title("Total number of games: full tournament and Swiss system")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(images / "swiss-claim-figure-5.png", dpi=110)
    plt.close(fig)


def grid(cells: list[Cell], width: float = 5.0, height: float = 3.8):
    pops = sorted({c.n for c in cells})
    games = [g for g in ("noiseless", "noisy") if any(c.game == g for c in cells)]
    fig, axes = plt.subplots(
        len(games), len(pops), figsize=(width * len(pops), height * len(games)), squeeze=False
    )
    where = {(c.game, c.n): axes[games.index(c.game)][pops.index(c.n)] for c in cells}
    return fig, axes, where


def accuracy_per_game_figure(cells: list[Cell], images: Path) -> None:
    """Tau-b against games per ranking, one curve per design (item 4)."""
    fig, axes, where = grid(cells)
    for c in cells:
        ax = where[(c.game, c.n)]
        for m in ROUND_METHODS:
            pts = [(g, c.accuracy_ci(m, r, "tau_b")) for (mm, r, g) in c.costs() if mm == m]
            xs = [p[0] for p in pts]
            ax.plot(xs, [p[1][0] for p in pts], marker="o", color=COLORS[m], label=LABEL[m])
            ax.fill_between(
                xs, [p[1][1] for p in pts], [p[1][2] for p in pts], color=COLORS[m], alpha=0.15
            )
        rr = c.accuracy_ci("round-robin", None, "tau_b")
        g = round_robin_games(c.n)
        ax.errorbar(
            [g], [rr[0]], yerr=[[rr[0] - rr[1]], [rr[2] - rr[0]]], fmt="s", color="tab:orange",
            capsize=3, label="one round robin",
        )
        ax.axvline(swiss_games(c.n), color="grey", lw=0.8, ls="--")
        ax.set_xscale("log")
        ticks = [r * (c.n // 2) for r in range(1, swiss_rounds(c.n) + 1)] + [g]
        ax.set_xticks(ticks, [str(t) for t in ticks], fontsize=7)
        ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
        ax.set_xlabel("games per ranking (log scale; dashed: the Swiss count)")
        ax.set_ylabel("tau-b against the reference")
        ax.set_ylim(0, 1)
        ax.set_title(c.label, fontsize=10)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8, loc="lower right")
    fig.suptitle(
        "Ranking accuracy per game spent\n(mean over seeds, 95% t interval over seeds)",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(images / "swiss-claim-accuracy-per-game.png", dpi=110)
    plt.close(fig)


def accuracy_figure(cells: list[Cell], images: Path) -> None:
    """The full-cost rankings: tau-b, champion agreement, elite overlap, per cell."""
    metrics = METRICS[:3]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    order = sorted(cells, key=lambda c: (c.n, c.game))
    methods = ["swiss", "random-pairing", "trueskill", "round-robin"]
    width = 0.8 / len(methods)
    for ax, (key, title) in zip(axes, metrics):
        for m_i, m in enumerate(methods):
            cis = []
            for c in order:
                r = None if m == "round-robin" else swiss_rounds(c.n)
                cis.append(c.accuracy_ci(m, r, key))
            xs = [i + (m_i - 1.5) * width for i in range(len(order))]
            ax.bar(
                xs,
                [x[0] for x in cis],
                width,
                yerr=[[x[0] - x[1] for x in cis], [x[2] - x[0] for x in cis]],
                capsize=2,
                color=COLORS[m],
                label=LABEL[m] if m != "round-robin" else "one round robin",
            )
        ax.set_xticks(range(len(order)))
        ax.set_xticklabels([f"{c.n}, {c.game}" for c in order], fontsize=8)
        ax.set_ylim(0, 1.05)
        ax.set_title(title, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8)
    fig.suptitle(
        "Agreement with the reference (pooled round robins):"
        " mean, 95% t interval over seeds",
        fontsize=10,
    )
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.savefig(images / "swiss-claim-accuracy.png", dpi=110)
    plt.close(fig)


def cross_figure(cells: list[Cell], images: Path) -> None:
    fig, axes, where = grid(cells)
    for c in cells:
        ax = where[(c.game, c.n)]
        for k_i, (key, label) in enumerate(
            [("equal_games", "equal games"), ("equal_generations", "equal generations")]
        ):
            t = c.outcome[key]
            for a_i, arm in enumerate(ARMS):
                scores = c.entrant_scores(key, arm)
                if not scores:
                    continue
                x = k_i * (len(ARMS) + 1) + a_i
                m, lo, hi = c.outcome_ci(key, arm)
                ax.bar(
                    x, m, yerr=[[m - lo], [hi - m]], capsize=3, color=COLORS[arm],
                    label=LABEL[arm] if k_i == 0 else None,
                )
                ax.plot([x] * len(scores), list(scores.values()), "k.", ms=3)
            at = f"{t['at_games']} games" if key == "equal_games" else f"gen. {t['at_generation']}"
            ax.text(k_i * (len(ARMS) + 1) + 1.5, 1.02, f"{label}\n({at})", ha="center", fontsize=8)
        ax.axhline(0.5, color="grey", lw=0.8, ls="--")
        ax.set_xticks([])
        ax.set_ylim(0, 1.12)
        ax.set_ylabel("champion's score against all others")
        ax.set_title(c.label, pad=22, fontsize=10)
    axes[0][0].legend(fontsize=7, loc="lower center", ncol=2)
    fig.suptitle(
        "Champions' cross-tournament\n(bar: mean over seeds with 95% t interval;"
        " dot: one champion)",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(images / "swiss-claim-cross-tournament.png", dpi=110)
    plt.close(fig)


def curves_figure(cells: list[Cell], images: Path) -> None:
    fig, axes, where = grid(cells)
    for c in cells:
        ax = where[(c.game, c.n)]
        for arm in ARMS:
            runs = [x for x in c.outcome["curves"] if x["ranking"] == arm]
            if not runs:
                continue
            for r in runs:
                ax.plot(
                    [p["games_total"] for p in r["curve"]],
                    [p["panel_score"] for p in r["curve"]],
                    color=COLORS[arm],
                    alpha=0.15,
                    lw=0.8,
                )
            length = min(len(r["curve"]) for r in runs)
            xs = [runs[0]["curve"][i]["games_total"] for i in range(length)]
            ys = [np.mean([r["curve"][i]["panel_score"] for r in runs]) for i in range(length)]
            ax.plot(xs, ys, color=COLORS[arm], lw=2, label=LABEL[arm])
        ax.axvline(c.outcome["equal_games"]["at_games"], color="grey", lw=0.8, ls="--")
        ax.set_xscale("log")
        ax.set_xlabel("games played by the run (log scale)")
        ax.set_ylabel("score against the panel")
        ax.set_ylim(0, 1)
        ax.set_title(c.label, fontsize=10)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.suptitle(
        "Hall-of-fame champions against the panel (the equal-games champions)\n"
        "thin: one run; thick: the mean over seeds",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(images / "swiss-claim-progress.png", dpi=110)
    plt.close(fig)


def row(*cells: object) -> None:
    print("| " + " | ".join(str(c) for c in cells) + " |")


def method_label(method: str, rounds: int | None, n: int) -> str:
    if method == "round-robin":
        return "one round robin"
    if rounds == swiss_rounds(n):
        return LABEL[method]
    return f"{LABEL[method]}, {rounds} round{'s' if rounds != 1 else ''}"


def summary_tables(cells: list[Cell]) -> None:
    """The report's tables across the cells: accuracy at full cost, its paired
    differences, and the cross-tournaments."""
    order = sorted(cells, key=lambda c: (c.n, c.game != "noiseless"))
    print("\n### Accuracy at full cost, every cell\n")
    row("cell", "ranking", "games", *[m[1] for m in METRICS])
    row(*["---"] * (3 + len(METRICS)))
    for c in order:
        for m, r, g in c.full():
            cis = [c.accuracy_ci(m, r, k) for k, _ in METRICS]
            row(f"{c.n}, {c.game}", method_label(m, r, c.n), g,
                *[fmt_ci(x, 2 if k == "champion_reference_place" else 3)
                  for x, (k, _) in zip(cis, METRICS)])  # fmt: skip
    print("\n### Paired differences in tau-b at full cost\n")
    pairs = [("swiss", "random-pairing"), ("trueskill", "random-pairing"), ("trueskill", "swiss"),
             ("round-robin", "swiss")]  # fmt: skip
    row("cell", *[f"{LABEL[a] if a != 'round-robin' else 'one round robin'} − {LABEL[b]}"
                  for a, b in pairs])  # fmt: skip
    row(*["---"] * (1 + len(pairs)))
    for c in order:
        full = swiss_rounds(c.n)
        at = {m: (m, None if m == "round-robin" else full) for m in ARMS}
        row(f"{c.n}, {c.game}",
            *[fmt_ci(c.accuracy_difference(at[a], at[b], "tau_b")) for a, b in pairs])  # fmt: skip
    for key in ("equal_games", "equal_generations"):
        print(f"\n### Cross-tournament at {key.replace('_', ' ')}\n")
        diffs = [("swiss", "round-robin"), ("trueskill", "swiss"), ("swiss", "random-pairing")]
        row("cell", *[LABEL[a] for a in ARMS], *[f"{LABEL[a]} − {LABEL[b]}" for a, b in diffs])
        row(*["---"] * (1 + len(ARMS) + len(diffs)))
        for c in order:
            row(f"{c.n}, {c.game}",
                *[fmt_ci(c.outcome_ci(key, a), 2) for a in ARMS],
                *[fmt_ci(c.outcome_difference(key, a, b), 2) for a, b in diffs])  # fmt: skip


def tables(cells: list[Cell]) -> None:
    for c in sorted(cells, key=lambda c: (c.n, c.game)):
        pops, trials = c.populations_measured()
        print(f"\n### {c.label}\n")
        print(
            f"{len(c.seeds)} seeds; {pops} saved populations x {trials} tournament seed(s);"
            f" reference: {c.accuracy['config']['reference_round_robins']} pooled round robins"
            f" ({c.accuracy['populations'][0]['trials'][0]['reference_games']} games)\n"
        )
        row("ranking", "games", *[m[1] for m in METRICS])
        row(*["---"] * (2 + len(METRICS)))
        for m, r, g in c.full():
            cis = [c.accuracy_ci(m, r, k) for k, _ in METRICS]
            row(
                method_label(m, r, c.n),
                g,
                *[fmt_ci(x, 2 if k == "champion_reference_place" else 3) for x, (k, _) in
                  zip(cis, METRICS)],
            )
        full = swiss_rounds(c.n)
        undefined = {f"{method_label(m, r, c.n)}": c.undefined(m, r, "tau_b")
                     for m, r, _ in c.costs() if c.undefined(m, r, "tau_b")}  # fmt: skip
        if undefined:
            print(f"\nundefined tau-b (cases of {c.case_count()}): {undefined}")
        print("\npaired differences in tau-b (within each case, then by seed):\n")
        for a, b in [
            (("swiss", full), ("random-pairing", full)),
            (("trueskill", full), ("random-pairing", full)),
            (("trueskill", full), ("swiss", full)),
            (("round-robin", None), ("swiss", full)),
        ]:
            d = c.accuracy_difference(a, b, "tau_b")
            print(f"- {method_label(*a, c.n)} minus {method_label(*b, c.n)}: {fmt_ci(d)}")
        print("\ntau-b per game spent:\n")
        row("games", *[LABEL[m] for m in ROUND_METHODS])
        row(*["---"] * (1 + len(ROUND_METHODS)))
        for r in range(1, full + 1):
            g = r * (c.n // 2)
            row(g, *[fmt_ci(c.accuracy_ci(m, r, "tau_b")) for m in ROUND_METHODS])
        rr = c.accuracy_ci("round-robin", None, "tau_b")
        print(f"\none round robin ({round_robin_games(c.n)} games): tau-b {fmt_ci(rr)}")
        for key in ("equal_games", "equal_generations"):
            t = c.outcome[key]
            at = (
                f"{t['at_games']} games a run"
                if key == "equal_games"
                else f"generation {t['at_generation']}"
            )
            print(
                f"\ncross-tournament at {key.replace('_', ' ')} ({at};"
                f" {t['games']} cross-tournament games):\n"
            )
            if c.unreached(key):
                print(f"runs that ended before {at}: {', '.join(c.unreached(key))}\n")
            row("arm", "champion's score (mean, 95% CI over seeds)", "generation of champions")
            row("---", "---", "---")
            for arm in ARMS:
                gens = sorted({e["generation"] for e in t["entrants"] if e["ranking"] == arm})
                if gens:
                    row(LABEL[arm], fmt_ci(c.outcome_ci(key, arm)), ", ".join(map(str, gens)))
            diffs = [
                f"{LABEL[a]} minus {LABEL[b]} {fmt_ci(c.outcome_difference(key, a, b))}"
                for a, b in [
                    ("swiss", "round-robin"),
                    ("swiss", "random-pairing"),
                    ("trueskill", "swiss"),
                    ("trueskill", "random-pairing"),
                ]
            ]
            print("\npaired differences: " + "; ".join(diffs))
            pairs = [
                f"{LABEL[h['arm']]} vs {LABEL.get(h['opponent'], h['opponent'])} {h['score']:.3f}"
                for h in t["head_to_head"]
            ]
            print("head to head (pooled games): " + "; ".join(pairs))
        print("\nruns (wall s: median [min, max] over seeds):\n")
        row("arm", "generations", "games a run", "wall s")
        row("---", "---", "---", "---")
        for arm in ARMS:
            runs = [r for r in c.summary["runs"] if r["ranking"] == arm]
            if runs:
                w = [r["wall_s"] for r in runs]
                row(
                    LABEL[arm],
                    runs[0]["generations"],
                    runs[0]["games_total"],
                    f"{np.median(w):.0f} [{min(w):.0f}, {max(w):.0f}]",
                )
        print(f"\nanalysis: {c.summary['analysis_wall_s']:.0f} s")


def compact(v: object) -> object:
    if isinstance(v, float):
        return round(v, 4)
    if isinstance(v, list):
        return [compact(x) for x in v]
    if isinstance(v, dict):
        return {k: compact(x) for k, x in v.items()}
    return v


def import_results(src: Path, dest: Path) -> None:
    dest.mkdir(parents=True, exist_ok=True)
    for k in ("summary", "accuracy", "outcome"):
        data = compact(json.loads((src / f"{k}.json").read_text()))
        if k == "outcome":
            # The per-generation log of every run (most of the file) stays in
            # the run directories' log.jsonl; the report uses the curves.
            for curve in data["curves"]:
                curve.pop("log", None)
        (dest / f"{k}.json").write_text(json.dumps(data, separators=(",", ":")) + "\n")
    shutil.copyfile(src / "experiment.toml", dest / "experiment.toml")


RESULT_FILES = ("experiment.toml", "summary.json", "accuracy.json", "outcome.json")


def missing_results(d: Path) -> list[str]:
    return [f for f in RESULT_FILES if not (d / f).is_file()]


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(
        description="The figures and tables of docs/swiss-claim.md.",
        usage="%(prog)s [--images DIR] [RESULTS_DIR ...]\n"
        "       %(prog)s --import OUT_DIR RESULTS_DIR",
    )
    parser.add_argument("results", nargs="*", type=Path, metavar="RESULTS_DIR",
                        help="default: docs/swiss-claim/pop{20,50}-{noisy,noiseless}")  # fmt: skip
    parser.add_argument("--images", type=Path, default=Path("runs/figures"), metavar="DIR",
                        help="where the swiss-claim-*.png go (default runs/figures)")  # fmt: skip
    parser.add_argument("--import", dest="import_from", type=Path, metavar="OUT_DIR",
                        help="copy an experiment's result files into RESULTS_DIR")  # fmt: skip
    args = parser.parse_args(argv)
    if args.import_from is not None:
        if len(args.results) != 1:
            parser.error("--import OUT_DIR takes exactly one RESULTS_DIR to copy into")
        if missing := missing_results(args.import_from):
            no = ", ".join(missing)
            parser.error(f"{args.import_from} is not an experiment's out_dir: no {no}")
        import_results(args.import_from, args.results[0])
        print(f"wrote {args.results[0]}")
        return 0
    dirs = args.results or [
        DOCS / "swiss-claim" / f"pop{n}-{g}" for n in (20, 50) for g in ("noisy", "noiseless")
    ]
    for d in dirs:
        if missing := missing_results(d):
            parser.error(f"{d}: no {', '.join(missing)} (an experiment's result files; see --help)")
    images = args.images
    images.mkdir(parents=True, exist_ok=True)
    figure_5(images)
    cells = [Cell(d) for d in dirs]
    accuracy_figure(cells, images)
    accuracy_per_game_figure(cells, images)
    cross_figure(cells, images)
    curves_figure(cells, images)
    summary_tables(cells)
    tables(cells)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

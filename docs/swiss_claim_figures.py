"""Figures and tables of docs/swiss-claim.md from the experiment's result files.

    .venv/bin/python docs/swiss_claim_figures.py [RESULTS_DIR ...]
    .venv/bin/python docs/swiss_claim_figures.py --import OUT_DIR RESULTS_DIR

Each RESULTS_DIR (default: docs/swiss-claim/pop20 and docs/swiss-claim/pop50)
holds the summary.json, accuracy.json and outcome.json that
`sos-evolve experiment CONFIG` writes into its out_dir. Writes
docs/images/swiss-claim-*.png and prints the report's tables as Markdown.
`--import` copies those three files from an experiment's out_dir, compacted
(no indentation, floats to 4 decimals), into RESULTS_DIR.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DOCS = Path(__file__).resolve().parent
IMAGES = DOCS / "images"
ARMS = ["swiss", "round-robin", "random-pairing"]
COLORS = {"swiss": "tab:blue", "round-robin": "tab:orange", "random-pairing": "tab:green"}
METHODS = ["swiss", "random-pairing", "round-robin-again"]
METHOD_LABEL = {
    "swiss": "Swiss",
    "random-pairing": "random pairing",
    "round-robin-again": "round robin, other seed",
}


def swiss_games(n: int) -> int:
    """ceil(log2 n) rounds of floor(n/2) games (SPEC 7)."""
    return (0 if n < 2 else math.ceil(math.log2(n))) * (n // 2)


def round_robin_games(n: int) -> int:
    return n * (n - 1) // 2


def load(d: Path) -> dict:
    return {
        k: json.loads((d / f"{k}.json").read_text()) for k in ("summary", "accuracy", "outcome")
    }


def figure_5() -> None:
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
    fig.savefig(IMAGES / "swiss-claim-figure-5.png", dpi=110)
    plt.close(fig)


def accuracy_figure(results: dict[int, dict]) -> None:
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    metrics = [
        ("tau_b", "Kendall tau-b (score keys)"),
        ("champion_agreement", "champion agreement"),
        ("elite_overlap", "elite overlap |top-k ∩ top-k| / k"),
    ]
    width = 0.8 / len(METHODS)
    pops = sorted(results)
    for ax, (key, title) in zip(axes, metrics):
        for m_i, m in enumerate(METHODS):
            means, sds = [], []
            for n in pops:
                s = {x["method"]: x for x in results[n]["accuracy"]["overall"]}[m][key]
                means.append(s["mean"])
                sds.append(s["sd"])
            xs = [p + (m_i - 1) * width for p in range(len(pops))]
            ax.bar(xs, means, width, yerr=sds, capsize=3, label=METHOD_LABEL[m])
        ax.set_xticks(range(len(pops)))
        ax.set_xticklabels([f"population {n}" for n in pops])
        ax.set_ylim(0, 1.05)
        ax.set_title(title, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    axes[1].legend(fontsize=8, loc="upper right")
    fig.suptitle(
        "Agreement with the round robin of the same population"
        " (mean ± sd over populations and seeds)"
    )
    fig.tight_layout()
    fig.savefig(IMAGES / "swiss-claim-accuracy.png", dpi=110)
    plt.close(fig)


def accuracy_by_generation_figure(results: dict[int, dict]) -> None:
    pops = sorted(results)
    fig, axes = plt.subplots(1, len(pops), figsize=(5.5 * len(pops), 3.6), squeeze=False)
    for ax, n in zip(axes[0], pops):
        groups = results[n]["accuracy"]["by_generation"]
        gens = [int(g["group"].split()[-1]) for g in groups]
        for m in METHODS:
            ys = [{x["method"]: x for x in g["summaries"]}[m]["tau_b"]["mean"] for g in groups]
            ax.plot(gens, ys, marker="o", label=METHOD_LABEL[m])
        ax.set_xlabel("generation of the population")
        ax.set_ylabel("Kendall tau-b against the round robin")
        ax.set_ylim(0, 1.05)
        ax.set_title(f"population {n}")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(IMAGES / "swiss-claim-accuracy-by-generation.png", dpi=110)
    plt.close(fig)


def cross_figure(results: dict[int, dict]) -> None:
    pops = sorted(results)
    fig, axes = plt.subplots(1, len(pops), figsize=(5.5 * len(pops), 3.8), squeeze=False)
    for ax, n in zip(axes[0], pops):
        o = results[n]["outcome"]
        for c_i, (key, label) in enumerate(
            [("equal_games", "equal games"), ("equal_generations", "equal generations")]
        ):
            t = o[key]
            for a_i, arm in enumerate(ARMS):
                x = c_i * (len(ARMS) + 1) + a_i
                arm_score = next((h["score"] for h in t["arms"] if h["arm"] == arm), None)
                if arm_score is None:
                    continue
                ax.bar(x, arm_score, color=COLORS[arm], label=arm if c_i == 0 else None)
                dots = [e["score"] for e in t["entrants"] if e["ranking"] == arm]
                ax.plot([x] * len(dots), dots, "k.", ms=5)
            where = (
                f"{t['at_games']} games"
                if key == "equal_games"
                else f"generation {t['at_generation']}"
            )
            ax.text(c_i * (len(ARMS) + 1) + 1, 1.02, f"{label}\n({where})", ha="center", fontsize=8)
        ax.axhline(0.5, color="grey", lw=0.8, ls="--")
        ax.set_xticks([])
        ax.set_ylim(0, 1.12)
        ax.set_ylabel("score against the other arms' champions")
        ax.set_title(f"population {n}", pad=22)
        ax.legend(fontsize=8, loc="lower center")
    fig.suptitle(
        "Champions cross-tournament (bar: arm vs other arms; dot: one champion vs all)",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(IMAGES / "swiss-claim-cross-tournament.png", dpi=110)
    plt.close(fig)


def curves_figure(results: dict[int, dict]) -> None:
    pops = sorted(results)
    fig, axes = plt.subplots(2, len(pops), figsize=(5.5 * len(pops), 7), squeeze=False)
    for col, n in enumerate(pops):
        o = results[n]["outcome"]
        at = o["equal_games"]["at_games"]
        for row, (title, pick) in enumerate(
            [
                (
                    "hall-of-fame champion vs the panel",
                    lambda c: [(p["games_total"], p["panel_score"]) for p in c["curve"]],
                ),
                (
                    "champion mean fitness in its ranking games (log)",
                    lambda c: [(r["games_total"], r["champion_mean_fitness"]) for r in c["log"]],
                ),
            ]
        ):
            ax = axes[row][col]
            for arm in ARMS:
                for i, c in enumerate(x for x in o["curves"] if x["ranking"] == arm):
                    pts = pick(c)
                    ax.plot(
                        [p[0] for p in pts],
                        [p[1] for p in pts],
                        color=COLORS[arm],
                        alpha=0.8,
                        lw=1.2,
                        label=arm if i == 0 else None,
                    )
            ax.axvline(at, color="grey", lw=0.8, ls="--")
            ax.set_xlabel("games played by the run")
            ax.set_title(f"population {n}: {title}", fontsize=9)
            ax.grid(alpha=0.3)
            if row == 0:
                ax.set_ylim(0, 1)
                ax.set_ylabel("score (wins + draws/2) / games")
            else:
                ax.set_yscale("log")
                ax.set_ylabel("fitness per game")
        axes[0][col].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(IMAGES / "swiss-claim-progress.png", dpi=110)
    plt.close(fig)


def fmt(s: dict) -> str:
    return f"{s['mean']:.3f} ± {s['sd']:.3f}"


def row(*cells: object) -> None:
    print("| " + " | ".join(str(c) for c in cells) + " |")


def tables(results: dict[int, dict]) -> None:
    for n in sorted(results):
        r = results[n]
        print(f"\n### Population {n}\n")
        row("arm", "seed", "generations", "games", "wall s")
        row(*["---"] * 5)
        for run in r["summary"]["runs"]:
            row(
                run["ranking"],
                run["seed"],
                run["generations"],
                run["games_total"],
                f"{run['wall_s']:.0f}",
            )
        print()
        head = ["method", "games / ranking", "tau-b", "tau (orders)", "champion agrees"]
        row(*head, "elite overlap", "champion's RR place", "n")
        row(*["---"] * 8)
        for s in r["accuracy"]["overall"]:
            row(
                METHOD_LABEL[s["method"]],
                s["games_per_ranking"],
                fmt(s["tau_b"]),
                fmt(s["tau_order"]),
                fmt(s["champion_agreement"]),
                fmt(s["elite_overlap"]),
                f"{s['champion_reference_place']['mean']:.2f}",
                s["tau_b"]["n"],
            )
        print("\nby generation (tau-b; champion agreement; elite overlap):\n")
        for g in r["accuracy"]["by_generation"]:
            cells = [
                f"{METHOD_LABEL[s['method']]} {s['tau_b']['mean']:.2f}; "
                f"{s['champion_agreement']['mean']:.2f}; {s['elite_overlap']['mean']:.2f}"
                for s in g["summaries"]
            ]
            print(f"- {g['group']}: " + " | ".join(cells))
        for key in ("equal_games", "equal_generations"):
            t = r["outcome"][key]
            if key == "equal_games":
                where = f"{t['at_games']} games"
            else:
                where = f"generation {t['at_generation']}"
            print(f"\ncross-tournament, {key.replace('_', ' ')} ({where}; {t['games']} games):\n")
            row("arm", "vs other arms: W-D-L", "score")
            row("---", "---", "---")
            for h in t["arms"]:
                row(h["arm"], f"{h['wins']}-{h['draws']}-{h['losses']}", f"{h['score']:.3f}")
            pairs = [f"{h['arm']} vs {h['opponent']} {h['score']:.3f}" for h in t["head_to_head"]]
            print("\nhead to head: " + "; ".join(pairs))
            entrants = [
                f"{e['ranking']} s{e['seed']} g{e['generation']} "
                f"({e['games_total']} games) {e['score']:.3f}"
                for e in t["entrants"]
            ]
            print("entrants: " + "; ".join(entrants))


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
        (dest / f"{k}.json").write_text(json.dumps(data, separators=(",", ":")) + "\n")


def main(argv: list[str]) -> None:
    if argv[:1] == ["--import"] and len(argv) == 3:
        import_results(Path(argv[1]), Path(argv[2]))
        return
    dirs = [Path(a) for a in argv] or [
        DOCS / "swiss-claim" / "pop20",
        DOCS / "swiss-claim" / "pop50",
    ]
    IMAGES.mkdir(exist_ok=True)
    figure_5()
    results = {}
    for d in dirs:
        r = load(d)
        results[r["summary"]["population"]] = r
    accuracy_figure(results)
    accuracy_by_generation_figure(results)
    cross_figure(results)
    curves_figure(results)
    tables(results)


if __name__ == "__main__":
    main(sys.argv[1:])

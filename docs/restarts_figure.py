"""Restarts: every attempt's evaluation win rate against chase over the player-steps
it trained, MAPPO's and IPPO's (docs/rl-baselines.md, "Restarts").

    .venv/bin/python docs/restarts_figure.py [--out DIR]

Reads the committed curves of docs/models/ALGO-restarts/ (curves-sS-attemptK.jsonl,
restarts-sS.json for the attempt each seed kept) and writes
DIR/ALGO-restarts-chase.png (DIR: default runs/figures; the committed copies are in
docs/images/).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DOCS = Path(__file__).resolve().parent
TITLES = {
    "mappo": "MAPPO restarts: 2 attempts of 550 s per training seed",
    "ippo": "IPPO restarts: 2 attempts of 1 740 s per training seed",
}


def draw(algo: str, out: Path) -> Path:
    runs = DOCS / "models" / f"{algo}-restarts"
    figure = out / f"{algo}-restarts-chase.png"
    fig, ax = plt.subplots(figsize=(8, 4.2))
    for record_path in sorted(runs.glob("restarts-s*.json")):
        record = json.loads(record_path.read_text())
        seed = record["seed"]
        color = f"C{seed}"
        for attempt in record["attempts"]:
            if not attempt["ran"]:
                continue
            k = attempt["attempt"]
            curves = (runs / f"curves-s{seed}-attempt{k}.jsonl").read_text().splitlines()
            rows = [json.loads(line) for line in curves]
            chase = [r for r in rows if r["opponent"] == "chase"]
            kept = k == record["chosen"]
            ax.plot([r["timesteps"] / 1e6 for r in chase], [r["fitness_win_rate"] for r in chase],
                    color=color, linestyle="-" if kept else ":", linewidth=1.8 if kept else 1.2,
                    label=f"seed {seed}, attempt {k}" + (" (kept)" if kept else ""))  # fmt: skip
    ax.set_xlabel("player-steps trained (millions)")
    ax.set_ylabel("win rate against chase, by fitness")
    ax.set_title(TITLES[algo] + " (20 games an evaluation)")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="upper left")
    fig.tight_layout()
    fig.savefig(figure, dpi=100)
    plt.close(fig)
    return figure


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/figures"),
                        help="where the figures go")  # fmt: skip
    out = parser.parse_args().out
    out.mkdir(parents=True, exist_ok=True)
    for algo in TITLES:
        print(draw(algo, out))


if __name__ == "__main__":
    main()

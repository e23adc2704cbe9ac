"""Plots the scaling figures of ``cargo run --release -p sos-evolve --example scaling``.

    cargo run --release -p sos-evolve --example scaling > benchmarks/scaling.json
    python benchmarks/plot_scaling.py benchmarks/scaling.json docs/images/scaling.png
"""

from __future__ import annotations

import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(src: str, out: str) -> None:
    data = json.load(open(src))
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    ts = data["team_size"]
    axes[0].plot([r["players_per_team"] for r in ts], [r["games_per_s"] for r in ts], "o-")
    axes[0].set(xlabel="players per team", ylabel="full games / s / core", yscale="log")
    axes[0].set_title("team size (hidden 6)")
    hid = data["hidden"]
    axes[1].plot([r["hidden"] for r in hid], [r["games_per_s"] for r in hid], "o-", color="C1")
    axes[1].set(xlabel="hidden neurons", ylabel="full games / s / core")
    axes[1].set_title("network size (11 a side)")
    pop = data["population"]
    n = [r["population"] for r in pop]
    axes[2].plot(n, [r["swiss_s"] for r in pop], "o-", label="Swiss system")
    axes[2].plot(n, [r["round_robin_s"] for r in pop], "s-", label="round robin")
    axes[2].set(xlabel="population", ylabel="seconds per generation", yscale="log")
    axes[2].set_title(f"ranking one generation ({data['threads']} threads)")
    axes[2].legend()
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(*sys.argv[1:3])

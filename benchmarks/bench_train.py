"""End-to-end RL training throughput (issue 16): player-steps per second, rollout plus
update, and where the time goes, for named recipes of ``sos-baselines train``.

Each recipe trains through the real command (``sos_soccer_env.rl.baselines.main``, the
code path of every run) for ``--timesteps`` player-steps against chase with no
evaluation games, and its ``run.json``'s ``timings_s`` is read back: the env's steps
(the Rust batch and the opponent's actions), the policy forwards and buffers, and the
updates. The recipes run in turn, ``--repeats`` rounds, so every recipe sees the same
load; the table gives each one's median and range. Run it on a quiet machine (nothing
else of yours running) and quote the load it prints::

    .venv/bin/python benchmarks/bench_train.py --timesteps 3000000 --repeats 3

Needs the ``rl`` extra.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import statistics
import tempfile
from pathlib import Path

#: name -> ``sos-baselines train`` arguments, every setting that matters for speed
#: written out (so a change of the defaults does not change a recipe).
_OLD = ["--num-matches", "32", "--n-steps", "128", "--n-epochs", "4"]
_NEW = ["--num-matches", "128", "--n-steps", "32", "--n-epochs", "2", "--batch-size", "11264"]
# The value targets (2026-12-24): before, the whistle ended the task and MAPPO's critic
# gave the team one value; since, the whistle is bootstrapped (IPPO: SB3's value of each
# terminal observation) and MAPPO's critic has an output a player.
_OLD_TARGETS = ["--whistle", "termination"]
_NEW_TARGETS = ["--whistle", "truncation"]
RECIPES = {
    # The defaults until 2026-12-17: 32 matches x 128 steps, 4 epochs of 4 096.
    "ippo-before": ["--algo", "ippo", *_OLD, "--batch-size", "4096", *_OLD_TARGETS],
    # The defaults since: 128 matches x 32 steps (the same 45 056 samples a rollout),
    # 2 epochs of 4 minibatches of 11 264.
    "ippo": ["--algo", "ippo", *_NEW, "--threads", "1", *_NEW_TARGETS],
    "ippo-2-threads": ["--algo", "ippo", *_NEW, "--threads", "2", *_NEW_TARGETS],
    # MAPPO as the study ran it (minibatches of 16 384) and with the new defaults.
    "mappo-before": ["--algo", "mappo", *_OLD, "--batch-size", "16384", *_OLD_TARGETS,
                     "--critic", "team"],
    "mappo": ["--algo", "mappo", *_NEW, "--threads", "1", *_NEW_TARGETS, "--critic", "player"],
    "mappo-2-threads": ["--algo", "mappo", *_NEW, "--threads", "2", *_NEW_TARGETS,
                        "--critic", "player"],
}  # fmt: skip


#: ``--quick`` (the test suite's check of this script): 4 matches, one small rollout.
QUICK = ["--num-matches", "4", "--batch-size", "704"]


def run_once(name: str, extra: list[str], timesteps: int, root: Path) -> dict:
    from sos_soccer_env.rl.baselines import main

    out = root / name
    argv = ["train", *extra, "--opponent", "chase", "--timesteps", str(timesteps),
            "--eval-every", str(10 * timesteps), "--eval-seeds", "1", "--eval-opponents",
            "still", "--seed", "0", "--no-progress", "--out", str(out)]  # fmt: skip
    with open(os.devnull, "w") as sink:
        with contextlib.redirect_stdout(sink):
            code = main(argv)
    if code != 0:
        raise SystemExit(f"bench_train: {name} failed with exit status {code}")
    summary = json.loads((out / "run.json").read_text())
    return {**summary["timings_s"], "timesteps": summary["timesteps"]}


def main(argv: list[str] | None = None) -> dict[str, list[dict]]:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--timesteps", type=int, default=3_000_000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--recipes", default=",".join(RECIPES), help="comma-separated names")
    parser.add_argument("--quick", action="store_true", help="4 matches a recipe (a check)")
    args = parser.parse_args(argv)
    names = [n for n in args.recipes.split(",") if n]
    unknown = [n for n in names if n not in RECIPES]
    if unknown:
        raise SystemExit(f"bench_train: unknown recipe(s) {unknown}; allowed: {list(RECIPES)}")
    print(f"machine: {os.cpu_count()} cores, load before: {os.getloadavg()[0]:.2f}")
    results: dict[str, list[dict]] = {n: [] for n in names}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeats):
            for name in names:
                extra = RECIPES[name] + (QUICK if args.quick else [])
                results[name].append(run_once(name, extra, args.timesteps, Path(tmp)))
    print(f"load after: {os.getloadavg()[0]:.2f}\n")
    print("| recipe | player-steps/s, median (range) | env step | policy and buffers | update |")
    print("|---|---|---|---|---|")
    for name in names:
        rows = results[name]
        rate = [r["player_steps_per_s"] for r in rows]
        # The breakdown of the median run, in microseconds per player-step.
        order = sorted(range(len(rows)), key=lambda i: rate[i])
        r = rows[order[len(order) // 2]]
        per = 1e6 / r["timesteps"]
        print(f"| {name} | {statistics.median(rate):,.0f} ({min(rate):,}-{max(rate):,}) "
              f"| {r['env_step_s'] * per:.2f} us | {r['policy_and_buffers_s'] * per:.2f} us "
              f"| {r['update_s'] * per:.2f} us |")  # fmt: skip
    return results


if __name__ == "__main__":
    main()

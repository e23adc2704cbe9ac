"""Local rounds against Ray rounds: games/s, and what a Ray task costs.

Plays rounds of ``--games`` games (default 150 and 1225: a Swiss round of a
population of 300, a round robin of 50) between random networks of the
paper's size (11 v 11, 300 cycles, 6 hidden neurons):

- local: ``_core.play_games`` on every core (what ``sos-evolve train`` does);
- ray: ``RayExecutor.play_round`` (default batching), and with fixed batch sizes;
- overheads: an empty Ray task's round trip, and a round of one game in one
  task against that game played locally (the fixed cost of a batch: the
  round's genes put, the task, the rows returned).

By default it starts a two-node cluster on this machine (a head and a second
node, ``--cpus-per-node`` each, as tests/test_ray.py does); ``--address``
uses a running cluster instead. Medians of ``--repeats`` rounds.

    .venv/bin/python benchmarks/bench_ray.py --repeats 5
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from sos_soccer_env import _core
from sos_soccer_env.cluster import ray_executor


def median_time(f, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def round_specs(games: int, teams: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    a = rng.integers(0, teams, games)
    b = (a + rng.integers(1, teams, games)) % teams
    seeds = rng.integers(0, 2**63, games, dtype=np.uint64) | (
        rng.integers(0, 2, games, dtype=np.uint64) << np.uint64(63)
    )
    return np.ascontiguousarray(np.stack([a.astype(np.uint64), b.astype(np.uint64), seeds], 1))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--address", default=None)
    p.add_argument("--cpus-per-node", type=int, default=1)
    p.add_argument("--games", type=int, nargs="+", default=[150, 1225])
    p.add_argument("--hidden", type=int, default=6)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    ray = ray_executor.require_ray()

    cluster = None
    if args.address is None:
        sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))
        from test_ray import LocalCluster

        cluster = LocalCluster(num_cpus=args.cpus_per_node)
        os.environ.update(cluster.env)
        args.address = cluster.address
    try:
        ray.init(address=args.address, log_to_driver=False)
        cpus = int(ray.cluster_resources().get("CPU", 1))
        config = json.dumps(json.loads(_core.default_config_json()))
        genes_per_team = (13 + args.hidden + 4 + 1) * (args.hidden + 4)
        teams = 300
        rng = np.random.default_rng(0)
        genes = rng.normal(0, 1, (teams, genes_per_team)).astype(np.float32)
        report: dict = {"cluster_cpus": cpus, "hidden": args.hidden, "rounds": []}

        @ray.remote(num_cpus=1)
        def empty():
            return None

        ray.get([empty.remote() for _ in range(2 * cpus)])  # workers up
        report["empty_task_round_trip_ms"] = 1e3 * median_time(
            lambda: ray.get(empty.remote()), 50
        )
        t = time.perf_counter()
        ray.get([empty.remote() for _ in range(200)])
        report["empty_tasks_pipelined_ms_per_task"] = 1e3 * (time.perf_counter() - t) / 200

        executor = ray_executor.RayExecutor(address=args.address)
        one = ray_executor.RayExecutor(address=args.address, games_per_task=1)
        executor.play_round(config, args.hidden, genes, round_specs(2 * cpus, teams, 1))
        # The fixed cost of a batch: one game in one task (genes put, task, rows back).
        local_one_game = median_time(
            lambda: _core.play_games(args.hidden, genes, round_specs(1, teams, 2), config, 1), 20
        )
        one_ray = median_time(
            lambda: one.play_round(config, args.hidden, genes, round_specs(1, teams, 2)), 20
        )
        report["one_game_local_ms"] = 1e3 * local_one_game
        report["one_game_one_task_ms"] = 1e3 * one_ray
        report["per_batch_overhead_ms"] = 1e3 * (one_ray - local_one_game)

        for n in args.games:
            specs = round_specs(n, teams, n)
            local = median_time(
                lambda s=specs: _core.play_games(args.hidden, genes, s, config, 0), args.repeats
            )
            local1 = median_time(
                lambda s=specs: _core.play_games(args.hidden, genes, s, config, 1), args.repeats
            )
            row = {
                "games": n,
                "local_all_cores_games_per_s": n / local,
                "local_one_thread_games_per_s": n / local1,
            }
            want = _core.play_games(args.hidden, genes, specs, config, 0)
            got = executor.play_round(config, args.hidden, genes, specs)
            assert np.array_equal(want, got), "Ray results differ from local ones"
            rt = median_time(
                lambda s=specs: executor.play_round(config, args.hidden, genes, s), args.repeats
            )
            row["ray_default_batch"] = executor.batch_size(n)
            row["ray_default_games_per_s"] = n / rt
            for size in (4, 16, 64):
                ex = ray_executor.RayExecutor(address=args.address, games_per_task=size)
                t = median_time(
                    lambda s=specs, e=ex: e.play_round(config, args.hidden, genes, s), args.repeats
                )
                row[f"ray_batch_{size}_games_per_s"] = n / t
            report["rounds"].append(row)
            print(json.dumps(row), file=sys.stderr)
        print(json.dumps(report, indent=2) if args.json else report)
    finally:
        if ray.is_initialized():
            ray.shutdown()
        if cluster is not None:
            cluster.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())

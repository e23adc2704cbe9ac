"""Evolution on a Ray cluster: every round of a ranking as Ray tasks.

A round of ``sos-evolve train`` is a list of games (team a, team b, seed).
:class:`RayExecutor` cuts it into batches, plays each batch as one Ray task
in Rust (``_core.play_games``, GIL released), and puts the results back by
game index. A game is a pure function of (config, genomes, seed) and results
travel as exact bits, so a Ray run writes the same champion, log (but for
wall times) and checkpoints as a local run with the same seed.

Faults: a task whose worker dies is run again by Ray (``max_retries``); a
result is only taken from a task that finished, at the game indices it was
given. If the driver dies, ``sos-evolve train --resume DIR --executor ray``
continues from the last checkpoint.

From the command line (the pip-installed ``sos-evolve``)::

    sos-evolve train --executor ray --address HEAD:6379 --population 100 --out runs/big

From Python::

    from sos_soccer_env.cluster import ray_executor
    ray_executor.train(ray_executor.RayExecutor(address="auto"), out="runs/big", population=100)

Every node needs this package installed (the same version) in the Python
that runs its Ray workers.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sos_soccer_env import _core
from sos_soccer_env.envs.config import build_config

#: Columns of a result row (uint64); the two fitness columns hold float64 bits.
RESULT_COLUMNS: tuple[str, ...] = tuple(_core.GAME_RESULT_COLUMNS)
COUNT_NAMES = (
    "coverage",
    "near_ball",
    "kicks",
    "counted_kicks",
    "counted_out_kicks",
    "out_kicks",
    "ball_towards_goal",
    "goals",
)

RAY_MISSING = (
    "the Ray executor needs Ray, which is not installed here: "
    "pip install '.[ray]' in the sos-soccer checkout (or pip install 'ray[default]>=2.9')"
)


def init_ray(address: str | None = None, **options: Any) -> None:
    """``ray.init(address, **options)``, started in the installed package's folder (see
    ``_in_the_installed_package_folder``): what every driver of this package calls."""
    ray = require_ray()
    with _in_the_installed_package_folder():
        ray.init(address=address, **options)


@contextlib.contextmanager
def _in_the_installed_package_folder():
    """``ray.init`` puts the driver's working directory first on every worker's
    ``sys.path``: started in a checkout after a plain install, the workers then import
    its source folder ``sos_soccer_env/`` (no compiled ``_core``) and every task fails.
    While Ray starts, the working directory is the folder that holds the package the
    driver imported, so that is what the workers find first."""
    here = os.getcwd()
    os.chdir(Path(__file__).resolve().parents[2])
    try:
        yield
    finally:
        os.chdir(here)


def require_ray():
    """Imports ray, or raises ImportError saying how to install it."""
    try:
        import ray
    except ImportError as err:
        raise ImportError(RAY_MISSING) from err
    return ray


def _config_json(match_config: Mapping[str, Any] | str | None) -> str:
    if isinstance(match_config, str):
        return match_config
    return json.dumps(build_config(**dict(match_config or {})))


def play_games(
    genes: np.ndarray,
    games: np.ndarray | Sequence[Sequence[int]],
    hidden: int,
    match_config: Mapping[str, Any] | str | None = None,
    threads: int = 1,
) -> np.ndarray:
    """Plays a batch of games in Rust (GIL released): one result row per game.

    ``genes``: (teams, genes) float32, one network of ``hidden`` hidden
    neurons per row (``EvolvedNetwork.num_genes``); ``games``: (games, 3)
    rows of (team a, team b, seed), sides as in ``sos-evolve`` (team a plays
    home when the seed's top bit is 0); ``match_config``: MatchConfig options
    (dict) or its JSON. Returns (games, 21) uint64 in ``RESULT_COLUMNS``
    order; :func:`decode_results` turns it into named arrays.
    """
    g = np.ascontiguousarray(genes, dtype=np.float32)
    s = np.ascontiguousarray(np.asarray(games, dtype=np.uint64).reshape(-1, 3))
    if g.ndim != 2:
        raise ValueError(f"genes have shape {g.shape}, expected (teams, genes)")
    return _core.play_games(int(hidden), g, s, _config_json(match_config), int(threads))


def decode_results(rows: np.ndarray) -> dict[str, np.ndarray]:
    """Result rows as ``score`` (games, 2), ``fitness`` (games, 2) float64,
    ``counts`` {name: (games, 2)} and ``cycles`` (games,); index 0 is home."""
    r = np.ascontiguousarray(rows, dtype=np.uint64)
    counts = {
        name: np.stack([r[:, 4 + k], r[:, 12 + k]], axis=1).astype(np.int64)
        for k, name in enumerate(COUNT_NAMES)
    }
    return {
        "score": r[:, 0:2].astype(np.int64),
        "fitness": np.ascontiguousarray(r[:, 2:4]).view(np.float64),
        "counts": counts,
        "cycles": r[:, 20].astype(np.int64),
    }


def _play_batch(config_json: str, hidden: int, genes: np.ndarray, games: np.ndarray, start: int):
    """One Ray task: games[start:start+len] of a round, played in Rust."""
    return start, _core.play_games(hidden, genes, games, config_json, 1)


class LocalBackend:
    """The backend protocol of :func:`train`, played in this process (a
    reference for other backends; ``sos-evolve train`` without ``--executor``
    is the same, faster)."""

    def __init__(self, threads: int = 0):
        self.threads = threads

    def play_round(self, config_json: str, hidden: int, genes: np.ndarray, games: np.ndarray):
        return _core.play_games(hidden, genes, games, config_json, self.threads)


@dataclass
class RoundStats:
    """What a :class:`RayExecutor` has done so far."""

    rounds: int = 0
    games: int = 0
    tasks: int = 0
    seconds: float = 0.0


class RayExecutor:
    """Plays each round as Ray tasks of ``games_per_task`` games.

    ``address``: the cluster (``"auto"``, ``"HOST:PORT"``, ``"ray://..."``);
    None starts a local Ray unless ``RAY_ADDRESS`` is set, and an
    initialized Ray is used as it is. ``games_per_task``: the batch size;
    None makes about ``tasks_per_cpu`` tasks per cluster CPU, but at least
    ``min_games_per_task`` games each (a task costs about a millisecond of
    Ray overhead, a game about as much). ``max_retries``: how often a task
    is rerun when its worker or node dies. ``init_options`` go to ``ray.init``.
    """

    def __init__(
        self,
        address: str | None = None,
        *,
        games_per_task: int | None = None,
        min_games_per_task: int = 16,
        tasks_per_cpu: int = 2,
        max_retries: int = 5,
        init_options: Mapping[str, Any] | None = None,
    ):
        for name, value, low in (
            ("games_per_task", games_per_task, 1),
            ("min_games_per_task", min_games_per_task, 1),
            ("tasks_per_cpu", tasks_per_cpu, 1),
            ("max_retries", max_retries, 0),
        ):
            if value is None and name == "games_per_task":
                continue
            if not isinstance(value, int) or isinstance(value, bool) or value < low:
                raise ValueError(f"{name} = {value!r}: expected an int >= {low}")
        ray = require_ray()
        self._ray = ray
        if not ray.is_initialized():
            init_ray(address, **{"log_to_driver": True, **dict(init_options or {})})
        self.games_per_task = games_per_task
        self.min_games_per_task = min_games_per_task
        self.tasks_per_cpu = tasks_per_cpu
        self.max_retries = max_retries
        self.stats = RoundStats()
        self._task = ray.remote(num_cpus=1, max_retries=max_retries, retry_exceptions=False)(
            _play_batch
        )

    def batch_size(self, games: int) -> int:
        """Games per task for a round of ``games`` games."""
        if self.games_per_task is not None:
            return self.games_per_task
        cpus = max(1, int(self._ray.cluster_resources().get("CPU", 1)))
        return max(self.min_games_per_task, math.ceil(games / (self.tasks_per_cpu * cpus)))

    def play_round(self, config_json: str, hidden: int, genes: np.ndarray, games: np.ndarray):
        """The round's results, one row per game in the order of ``games``."""
        t0 = time.perf_counter()
        games = np.ascontiguousarray(games, dtype=np.uint64)
        k = len(games)
        out = np.zeros((k, len(RESULT_COLUMNS)), np.uint64)
        if k == 0:
            return out
        size = self.batch_size(k)
        genes_ref = self._ray.put(np.ascontiguousarray(genes, dtype=np.float32))
        starts = list(range(0, k, size))
        refs = [
            self._task.remote(config_json, hidden, genes_ref, games[s : s + size], s)
            for s in starts
        ]
        filled = np.zeros(k, bool)
        for s, (start, rows) in zip(starts, self._ray.get(refs)):
            n = min(size, k - s)
            if start != s or rows.shape != (n, len(RESULT_COLUMNS)):
                raise RuntimeError(
                    f"task for games {s}..{s + n} returned games {start}.. of shape {rows.shape}"
                )
            out[s : s + n] = rows
            filled[s : s + n] = True
        if not filled.all():
            raise RuntimeError(f"games without a result: {np.flatnonzero(~filled)[:10]}")
        self.stats.rounds += 1
        self.stats.games += k
        self.stats.tasks += len(starts)
        self.stats.seconds += time.perf_counter() - t0
        return out


def train_cli(args: Sequence[str], backend: Any) -> int:
    """Runs ``sos-evolve`` with ``args`` (no program name; ``train ...``) and
    every round played by ``backend.play_round(config_json, hidden, genes,
    games)``. Returns the exit code."""
    return _core.train_cli(["sos-evolve", *map(str, args)], backend)


def train(backend: Any = None, **options: Any) -> Path:
    """``sos-evolve train`` with every round played by ``backend`` (default: a
    :class:`RayExecutor` on ``RAY_ADDRESS`` or a local Ray). ``options`` are
    the flags of ``sos-evolve train`` as keywords (``out="runs/x"``,
    ``population=40``, ``resume="runs/x"``, ``quiet=True``, ...). Returns the
    run directory; raises RuntimeError when the run fails."""
    if backend is None:
        backend = RayExecutor()
    args = ["train"]
    for name, value in options.items():
        flag = "--" + name.replace("_", "-")
        if value is True:
            args.append(flag)
        elif value is not False and value is not None:
            args += [flag, str(value)]
    code = train_cli(args, backend)
    if code != 0:
        raise RuntimeError(f"sos-evolve {' '.join(args)} failed (exit code {code}; see above)")
    return Path(options.get("resume") or options.get("out") or "runs/default")

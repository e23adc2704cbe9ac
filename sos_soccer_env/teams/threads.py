"""How many threads torch policies get, so that games and training fit the machine.

torch starts one intra-op thread per core it sees. The networks here are small (a
64 x 64 MLP over at most 256 matches x 11 players a step), so on cores that other
processes share those threads mostly wait for each other: evaluating a MAPPO model
in ``sos-league`` on a loaded 2-core machine took 19.7 s a game with torch's
default and 0.42 s with one thread (issue 37). So games between torch policies
(``study.league.play_games``: the league, the baselines' evaluations, ``sos-study``)
run with ``INFERENCE_THREADS`` unless told otherwise, and a command that runs
``workers`` processes at once gives each ``threads_per_worker(workers)``: the cores
this process may use (``os.sched_getaffinity``) shared out, at least one.
"""

from __future__ import annotations

import os
import sys
from contextlib import contextmanager

#: Torch threads of games between policies (the league, the evaluations).
INFERENCE_THREADS = 1


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity; all of them where the
    platform has no affinity)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # macOS and Windows have no sched_getaffinity
        return max(1, os.cpu_count() or 1)


def threads_per_worker(workers: int = 1) -> int:
    """Threads for each of ``workers`` processes run at once: the usable cores divided
    among them, at least 1 (so ``workers`` beyond the cores get one each)."""
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers!r}")
    return max(1, usable_cores() // workers)


def check_threads(threads: int, flag: str = "--threads") -> int:
    """``threads`` if it is a count torch accepts (>= 1), else a one-line error."""
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ValueError(f"{flag} must be an integer >= 1, got {threads!r}")
    return threads


@contextmanager
def torch_threads(threads: int | None):
    """Within the block torch uses ``threads`` intra-op threads, and the caller's count
    again after it (None: leave it). Nothing happens where torch was never imported:
    then no torch policy is playing."""
    torch = sys.modules.get("torch")
    if threads is None or torch is None:
        yield
        return
    check_threads(threads, "threads")
    before = torch.get_num_threads()
    if before != threads:
        torch.set_num_threads(threads)
    try:
        yield
    finally:
        if torch.get_num_threads() != before:
            torch.set_num_threads(before)

"""Torch threads that fit the machine (issue 37, item 4): games between torch policies
run with one thread unless told otherwise, and the caller's count comes back after them;
a command running several workers gives each the usable cores shared out."""

from __future__ import annotations

import numpy as np
import pytest

from sos_soccer_env.teams import threads


def test_threads_per_worker_shares_out_the_cores_this_process_may_use(monkeypatch):
    monkeypatch.setattr(threads.os, "sched_getaffinity", lambda pid: {0, 1, 2, 3, 4, 5},
                        raising=False)  # fmt: skip
    assert threads.usable_cores() == 6
    assert [threads.threads_per_worker(w) for w in (1, 2, 4, 6, 8)] == [6, 3, 1, 1, 1]
    with pytest.raises(ValueError, match="workers must be >= 1"):
        threads.threads_per_worker(0)
    # Without an affinity (macOS, Windows): every core.
    monkeypatch.delattr(threads.os, "sched_getaffinity", raising=False)
    monkeypatch.setattr(threads.os, "cpu_count", lambda: 3)
    assert threads.usable_cores() == 3
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="--threads must be an integer >= 1"):
            threads.check_threads(bad)


class ThreadsSeen:
    """A stateless team that stands still and notes torch's thread count at each act."""

    stateless = True

    def __init__(self):
        self.seen = set()

    def reset(self, seed=None):
        pass

    def act(self, observations):
        import torch

        self.seen.add(torch.get_num_threads())
        return np.zeros((len(observations), 4), np.float32)


def test_games_between_torch_policies_run_on_one_thread_and_give_the_caller_s_back():
    torch = pytest.importorskip("torch")
    from sos_soccer_env.rl.evaluation import against_opponents
    from sos_soccer_env.study.league import play_games, run_league
    from sos_soccer_env.teams.policies import load_policy

    before = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        team = ThreadsSeen()
        play_games([(team, load_policy("still"), 1)], max_cycles=3)
        assert team.seen == {1}
        assert torch.get_num_threads() == 2  # the caller's count again
        team = ThreadsSeen()
        play_games([(team, load_policy("still"), 1)], max_cycles=3, threads=3)
        assert team.seen == {3} and torch.get_num_threads() == 2
        team = ThreadsSeen()
        play_games([(team, load_policy("still"), 1)], max_cycles=3, threads=None)  # the caller's
        assert team.seen == {2}
        team = ThreadsSeen()
        against_opponents(team, [("still", ThreadsSeen())], [1], 3)
        assert team.seen == {1} and torch.get_num_threads() == 2
        league = run_league([("a", "still"), ("b", "chase")], seeds=1, bootstrap=0,
                            max_cycles=3, threads=1)  # fmt: skip
        assert league["games_played"] == 2
    finally:
        torch.set_num_threads(before)


def test_the_league_command_defaults_to_one_thread_and_refuses_a_bad_count(tmp_path, capsys):
    from sos_soccer_env.study import league

    assert league.build_parser().parse_args(["still", "chase"]).threads == 1
    code = league.main(["still", "chase", "--threads", "0", "--out", str(tmp_path)])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert err == "sos-league: --threads must be an integer >= 1, got 0"


def test_restarts_warn_when_their_attempts_ask_for_more_threads_than_cores(monkeypatch):
    pytest.importorskip("stable_baselines3")
    from sos_soccer_env.rl.restarts import oversubscription

    monkeypatch.setattr(threads.os, "sched_getaffinity", lambda pid: {0, 1}, raising=False)
    assert oversubscription(2, 1) is None and oversubscription(1, 2) is None
    warning = oversubscription(2, 2)
    assert "4 threads on 2 usable cores" in warning and "--threads 1 fits" in warning

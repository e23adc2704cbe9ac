"""PettingZoo's own conformance tests on the parallel and AEC views."""

import sys

import numpy as np
import pettingzoo
import pytest
from pettingzoo.test import (
    api_test,
    max_cycles_test,
    parallel_api_test,
    parallel_seed_test,
    seed_test,
)

import sos_soccer_env


def test_parallel_api():
    parallel_api_test(sos_soccer_env.parallel_env(), num_cycles=400)


def test_parallel_api_small_team_normalized():
    parallel_api_test(
        sos_soccer_env.parallel_env(players_per_team=3, normalize=True, noise=True), num_cycles=100
    )


def test_aec_api():
    api_test(sos_soccer_env.env(max_cycles=60), num_cycles=100)


def test_parallel_seed():
    parallel_seed_test(lambda: sos_soccer_env.parallel_env(noise=True, start_jitter=1.0))


def test_aec_seed():
    seed_test(
        lambda: sos_soccer_env.env(noise=True, start_jitter=1.0, max_cycles=40), num_cycles=20
    )


def test_max_cycles():
    max_cycles_test(sys.modules["sos_soccer_env"])


def test_registered_with_pettingzoo():
    par = pettingzoo.make("parallel", sos_soccer_env.PETTINGZOO_ID, players_per_team=2)
    assert isinstance(par, sos_soccer_env.SoccerParallelEnv)
    assert par.possible_agents == ["home_0", "home_1", "away_0", "away_1"]
    aec = pettingzoo.make("aec", sos_soccer_env.PETTINGZOO_ID)
    assert isinstance(aec, pettingzoo.AECEnv)


def test_agents_spaces_and_metadata():
    env = sos_soccer_env.parallel_env()
    assert env.possible_agents == [f"home_{i}" for i in range(11)] + [
        f"away_{i}" for i in range(11)
    ]
    assert env.metadata["name"] == "sos_soccer_v0"
    assert env.metadata["is_parallelizable"] is True
    assert env.metadata["render_fps"] == 5
    obs_space = env.observation_space("home_0")
    assert obs_space is env.observation_space("home_0")
    assert obs_space.shape == (13,) and obs_space.dtype == np.float32
    np.testing.assert_array_equal(obs_space.low, [0, -180, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, -180])
    np.testing.assert_array_equal(
        obs_space.high, [140, 180, 140, 140, 140, 140, 140, 140, 2, 140, 140, 140, 180]
    )
    act = env.action_space("away_10")
    np.testing.assert_array_equal(act.low, [-100, -180, 0, -180])
    np.testing.assert_array_equal(act.high, [100, 180, 100, 180])
    norm = sos_soccer_env.parallel_env(normalize=True)
    np.testing.assert_array_equal(norm.action_space("home_0").low, [-1, -1, -1, -1])
    np.testing.assert_array_equal(norm.observation_space("home_0").high[[0, 1, 8]], [1, 1, 1])
    obs, infos = env.reset(seed=3)
    assert infos["home_4"] == {"team": "home"} and infos["away_0"] == {"team": "away"}
    for agent, o in obs.items():
        assert env.observation_space(agent).contains(o)
    state = env.state()
    assert state.shape == env.state_space.shape == (22 * 5 + 7,)


@pytest.mark.parametrize("n", [1, 5, 30])
def test_team_sizes(n):
    env = sos_soccer_env.parallel_env(players_per_team=n, max_cycles=10)
    obs, _ = env.reset(seed=0)
    assert len(obs) == 2 * n
    while env.agents:
        obs, *_ = env.step({a: env.action_space(a).sample() for a in env.agents})

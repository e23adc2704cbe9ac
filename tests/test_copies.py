"""Pickling and deep copies of every env kind: a copy made mid-game plays on the same game.

Vectorizing wrappers (SB3's SubprocVecEnv, SuperSuit, Ray) move envs between
processes with pickle, and search or planning code forks a game with
copy.deepcopy. The match state is plain data, so a copy must continue the very
game the original plays: same observations, rewards and results, step by step.
"""

from __future__ import annotations

import copy
import pickle
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import sos_soccer_env
from sos_soccer_env.envs.parallel import SoccerParallelEnv
from sos_soccer_env.teams.policies import EvolvedTeam

COPIES = {
    "pickle": lambda env: pickle.loads(pickle.dumps(env)),
    "deepcopy": copy.deepcopy,
}

# Noise on: the copy must also carry the match's random stream, not only positions.
NOISY = {"noise": True, "max_cycles": 40, "players_per_team": 3}


def _dict_actions(env, rng):
    return {
        a: rng.uniform(env.action_space(a).low, env.action_space(a).high).astype(np.float32)
        for a in env.agents
    }


def _same(a, b):
    np.testing.assert_array_equal(np.asarray(a), np.asarray(b))


@pytest.mark.parametrize("how", COPIES)
def test_parallel_env_copy_continues_the_game(how):
    env = sos_soccer_env.parallel_env(**NOISY)
    env.reset(seed=5)
    rng = np.random.default_rng(0)
    for _ in range(15):
        env.step(_dict_actions(env, rng))
    twin = COPIES[how](env)
    assert twin.agents == env.agents and twin is not env
    _same(twin.state(), env.state())
    while env.agents:
        actions = _dict_actions(env, rng)
        mine, theirs = env.step(actions), twin.step(actions)
        for part in range(4):
            assert mine[part].keys() == theirs[part].keys()
            for agent in mine[part]:
                _same(mine[part][agent], theirs[part][agent])
    assert twin.agents == [] and twin.result() == env.result()
    # The copy is independent: stepping it does not move the original.
    env.reset(seed=9)
    twin.reset(seed=9)
    twin.step({a: np.zeros(4) for a in twin.agents})
    assert env.state()[-3] == 0 and twin.state()[-3] == 1


def test_a_fresh_env_pickles_and_an_unreset_copy_still_asks_for_reset():
    env = sos_soccer_env.parallel_env(players_per_team=2)
    twin = pickle.loads(pickle.dumps(env))
    assert isinstance(twin, SoccerParallelEnv) and twin.config == env.config
    with pytest.raises(ValueError, match="before reset"):
        twin.step({})
    # The next unseeded reset of a copy draws what the original's draws.
    env.reset(seed=3)
    twin = copy.deepcopy(env)
    env.reset()
    twin.reset()
    assert twin.seed_used == env.seed_used


@pytest.mark.parametrize("how", COPIES)
def test_aec_env_copy_continues_the_game(how):
    env = sos_soccer_env.env(**NOISY)
    env.reset(seed=2)
    rng = np.random.default_rng(1)
    for _ in range(3 * len(env.possible_agents) + 2):  # mid-cycle: two agents have acted
        env.step(env.action_space(env.agent_selection).sample())
    twin = COPIES[how](env)
    assert twin.agent_selection == env.agent_selection
    turns = 0
    while env.agents:
        agent = env.agent_selection
        assert twin.agent_selection == agent
        for a, b in zip(env.last(), twin.last()):
            if isinstance(a, dict):
                assert a.keys() == b.keys()
                for k in a:
                    _same(a[k], b[k])
            else:
                _same(a, b)
        done = env.terminations[agent] or env.truncations[agent]
        action = None if done else rng.uniform(-50, 50, 4).astype(np.float32)
        env.step(action)
        twin.step(action)
        turns += 1
    assert twin.agents == [] and turns > 100
    assert twin.unwrapped.result() == env.unwrapped.result()


CHAMPION = Path(__file__).resolve().parents[1] / "docs" / "champions" / "default.json"


@pytest.mark.parametrize("how", COPIES)
@pytest.mark.parametrize("opponent", ["random", "chase", "evolved"])
def test_team_env_copy_continues_the_game_with_its_bot(how, opponent):
    # Team-v0 as gym.make builds it (with Gymnasium's wrappers); the random bot's
    # own stream, and an evolved team's recurrent state, must travel too.
    if opponent == "evolved":
        opponent = EvolvedTeam.load(CHAMPION, players=NOISY["players_per_team"])
    env = gym.make(sos_soccer_env.GYMNASIUM_ID, opponent=opponent, **NOISY)
    obs, _ = env.reset(seed=4)
    rng = np.random.default_rng(2)
    for _ in range(10):
        obs, *_ = env.step(env.action_space.sample())
    twin = COPIES[how](env)
    if isinstance(opponent, EvolvedTeam):
        state = env.unwrapped.opponent._net.state()
        assert any(v != 0.0 for v in state)  # mid-game memory, not the start's zeros
        assert twin.unwrapped.opponent._net.state() == state
    terminated = False
    while not terminated:
        action = rng.uniform(-100, 100, env.action_space.shape).astype(np.float32)
        mine, theirs = env.step(action), twin.step(action)
        _same(mine[0], theirs[0])
        assert mine[1:4] == theirs[1:4]
        for k in mine[4]:
            _same(mine[4][k], theirs[4][k])
        terminated = mine[2]
    assert twin.unwrapped.result() == env.unwrapped.result()


@pytest.mark.parametrize("how", COPIES)
@pytest.mark.parametrize("kind", ["matches", "agents"])
def test_vector_envs_copy_continue_their_games_across_autoresets(how, kind):
    make = sos_soccer_env.vector_env if kind == "matches" else sos_soccer_env.agent_vector_env
    env = make(3, **{**NOISY, "max_cycles": 12})
    env.reset(seed=7)
    rng = np.random.default_rng(3)
    for _ in range(17):  # past the first game's end: a match has been autoreset
        env.step(rng.uniform(-100, 100, env.action_space.shape).astype(np.float32))
    twin = COPIES[how](env)
    for _ in range(30):
        action = rng.uniform(-100, 100, env.action_space.shape).astype(np.float32)
        mine, theirs = env.step(action), twin.step(action)
        for part in range(4):
            _same(mine[part], theirs[part])
        assert mine[4].keys() == theirs[4].keys()


def test_a_snapshot_that_does_not_fit_is_a_clear_error():
    from sos_soccer_env import _core

    batch = _core.Batch('{"players_per_team": 2}', [0])
    text = batch.snapshot_json()
    assert _core.Batch.from_snapshot_json(text).snapshot_json() == text
    with pytest.raises(ValueError, match="not a batch snapshot"):
        _core.Batch.from_snapshot_json('{"config": {}}')
    broken = text.replace('"cycle":0', '"cycle":999999')
    assert broken != text
    with pytest.raises(ValueError, match=r"snapshot.state.cycle.*max_cycles"):
        _core.Batch.from_snapshot_json(broken)

"""The Gymnasium view: one team as one agent against a fixed opponent."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sos_soccer_env
from sos_soccer_env import SoccerTeamEnv


@pytest.mark.parametrize("opponent", ["still", "chase", "random"])
def test_check_env(opponent):
    check_env(SoccerTeamEnv(opponent=opponent, max_cycles=50), skip_render_check=True)


def test_check_env_normalized_away():
    check_env(SoccerTeamEnv(team="away", normalize=True, max_cycles=30), skip_render_check=True)


def test_registered_and_shapes():
    env = gym.make(sos_soccer_env.GYMNASIUM_ID, opponent="still")
    obs, info = env.reset(seed=0)
    assert obs.shape == (11, 13) and env.action_space.shape == (11, 4)
    assert info["team"] == 0 and info["cycles"] == 0
    np.testing.assert_array_equal(info["score"], [0, 0])
    env.close()


class CountingPolicy:
    def __init__(self):
        self.resets = 0
        self.calls = 0

    def reset(self):
        self.resets += 1

    def act(self, obs):
        self.calls += 1
        assert obs.shape == (11, 13)
        return np.zeros((11, 4), np.float32)


def test_policy_object_as_opponent_and_final_info():
    policy = CountingPolicy()
    env = SoccerTeamEnv(opponent=policy, max_cycles=20)
    env.reset(seed=1)
    terminated = False
    steps = 0
    chase = sos_soccer_env.make_bot("chase")
    obs = env.reset(seed=1)[0]
    while not terminated:
        obs, reward, terminated, truncated, info = env.step(chase.act(obs))
        steps += 1
        assert not truncated
    assert steps == 20 and policy.calls == 20 and policy.resets == 2
    assert set(info) == {"team", "score", "fitness", "cycles"} and info["cycles"] == 20
    final = env.result()
    assert tuple(final["score"].values()) == info["score"] and "guidelines" in final
    with pytest.raises(ValueError, match="game is over"):
        env.step(np.zeros((11, 4)))
    # A new game after the final whistle plays normally.
    env.reset(seed=2)
    _, _, terminated, _, _ = env.step(np.zeros((11, 4)))
    assert not terminated


def test_bad_team_env_input():
    with pytest.raises(ValueError, match="team must be 'home' or 'away'"):
        SoccerTeamEnv(team="left")
    with pytest.raises(ValueError, match="opponent must be a bot name"):
        SoccerTeamEnv(opponent=42)
    env = SoccerTeamEnv(max_cycles=5)
    with pytest.raises(ValueError, match="before reset"):
        env.step(np.zeros((11, 4)))
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"expected \(11, 4\)"):
        env.step(np.zeros((10, 4)))
    with pytest.raises(ValueError, match="home_3 index 0"):
        bad = np.zeros((11, 4))
        bad[3, 0] = np.nan
        env.step(bad)
    env.step(np.zeros((11, 4)))

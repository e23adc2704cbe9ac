"""The game as a user sees it: determinism, infos, rewards, bots."""

import numpy as np
import pytest

import sos_soccer_env
from sos_soccer_env import make_bot


def play(env, seed, policy_seed=7):
    """A whole game with seeded random actions; returns every step's outputs."""
    rng = np.random.default_rng(policy_seed)
    obs, infos = env.reset(seed=seed)
    history = [(obs, infos)]
    while env.agents:
        actions = {
            a: rng.uniform(env.action_space(a).low, env.action_space(a).high).astype(np.float32)
            for a in env.agents
        }
        history.append(env.step(actions))
    return history


def flatten(history):
    out = []
    for item in history:
        obs = item[0]
        out.append(np.stack([obs[a] for a in sorted(obs)]))
        if len(item) == 5:
            out.append(np.array([item[1][a] for a in sorted(item[1])]))
    return out


def test_whole_game_is_deterministic():
    a = play(sos_soccer_env.parallel_env(noise=True), seed=123)
    b = play(sos_soccer_env.parallel_env(noise=True), seed=123)
    assert len(a) == len(b) == 301
    for x, y in zip(flatten(a), flatten(b)):
        np.testing.assert_array_equal(x, y)
    for x, y in zip(a[1:], b[1:]):
        for agent in x[4]:
            assert x[4][agent].keys() == y[4][agent].keys()
            for key, value in x[4][agent].items():
                np.testing.assert_array_equal(value, y[4][agent][key], err_msg="identical infos")
        assert x[2] == y[2] and x[3] == y[3]
    assert a[-1][4]["home_0"]["cycles"] == 300


def test_other_seed_with_jitter_gives_another_start():
    env = sos_soccer_env.parallel_env(start_jitter=1.0)
    first, _ = env.reset(seed=1)
    again, _ = env.reset(seed=1)
    other, _ = env.reset(seed=2)
    np.testing.assert_array_equal(first["home_3"], again["home_3"])
    assert not np.array_equal(first["home_3"], other["home_3"])


def test_final_whistle_is_a_termination_with_results():
    # The paper's game (no jitter): the formation is exactly mirrored.
    env = sos_soccer_env.parallel_env(max_cycles=25, start_jitter=0.0)
    env.reset(seed=0)
    for _ in range(24):
        _, _, term, trunc, info = env.step({a: np.zeros(4) for a in env.agents})
        assert not any(term.values()) and not any(trunc.values())
        assert set(info["home_0"]) == {"team", "score", "fitness", "cycles"}
    _, _, term, trunc, info = env.step({a: np.zeros(4) for a in env.agents})
    assert all(term.values()) and not any(trunc.values())
    assert env.agents == []
    assert info["away_2"]["team"] == 1 and info["away_2"]["cycles"] == 25
    np.testing.assert_array_equal(info["away_2"]["fitness"], [32.0, 32.0])
    # The full summary: result(), after the final whistle until the next reset.
    final = env.result()
    assert final["score"] == {"home": 0, "away": 0}
    assert set(final["guidelines"]["home"]) >= {"coverage", "near_ball", "kicks", "goals"}
    # One coverage sample at cycle 25: the mirrored formation splits the 64 checkpoints.
    assert final["guidelines"]["home"]["coverage"] == final["guidelines"]["away"]["coverage"] == 32
    assert final["fitness"]["home"] == 32.0


def test_fitness_rewards_sum_to_fitness_over_goal_weight():
    env = sos_soccer_env.parallel_env()
    chase = make_bot("chase")
    obs, _ = env.reset(seed=4)
    total = {"home": 0.0, "away": 0.0}
    while env.agents:
        home = chase.act(np.stack([obs[f"home_{i}"] for i in range(11)]))
        actions = {f"home_{i}": home[i] for i in range(11)}
        actions.update({f"away_{i}": np.zeros(4, np.float32) for i in range(11)})
        obs, rew, _, _, info = env.step(actions)
        total["home"] += rew["home_0"]
        total["away"] += rew["away_0"]
    final = env.result()
    np.testing.assert_array_equal(info["home_0"]["fitness"], list(final["fitness"].values()))
    for team in ("home", "away"):
        assert total[team] == pytest.approx(final["fitness"][team] / 1e7, abs=1e-5)
    # Chasing and kicking at the goal beats standing still, on guideline points at least.
    assert final["fitness"]["home"] > final["fitness"]["away"]
    assert final["guidelines"]["home"]["kicks"] > 0


@pytest.mark.parametrize("mode", ["zero_sum", "goals"])
def test_reward_modes_are_zero_sum(mode):
    env = sos_soccer_env.parallel_env(reward_mode=mode, max_cycles=60)
    chase = make_bot("chase")
    obs, _ = env.reset(seed=0)
    while env.agents:
        acts = chase.act(np.stack([obs[a] for a in env.possible_agents]))
        obs, rew, *_ = env.step(dict(zip(env.possible_agents, acts)))
        assert rew["home_0"] == pytest.approx(-rew["away_0"])


def test_bots_shapes_and_normalized_units():
    obs = np.zeros((11, 13), dtype=np.float32)
    for name in sos_soccer_env.BOTS:
        for normalize in (False, True):
            bot = make_bot(name, normalize=normalize, seed=0)
            bot.reset()
            act = bot.act(obs)
            assert act.shape == (11, 4) and act.dtype == np.float32
            space = sos_soccer_env.parallel_env(normalize=normalize).action_space("home_0")
            assert all(space.contains(a) for a in act)
    with pytest.raises(ValueError, match="built-in bots: still, random, chase"):
        make_bot("goalie")

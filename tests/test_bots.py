"""The bot ladder: one Rust implementation behind the Python bots, the envs and the trainer.

The Python bots used to be numpy code; ``still`` and ``chase`` must act exactly as that
code did on the same observations (pinned here against it, written out again), and
``random`` must keep its contract: uniform over the raw bounds, its own seeded stream.
"""

from __future__ import annotations

import numpy as np
import pytest

import sos_soccer_env
from sos_soccer_env.envs.parallel import play_game


def _old_chase(obs: np.ndarray) -> np.ndarray:
    """The removed Python ChaseBot.act_raw, verbatim."""
    ball_dir = obs[:, 1]
    goal_dir = obs[:, 12]
    act = np.empty((obs.shape[0], 4), dtype=np.float32)
    act[:, 1] = ball_dir
    act[:, 0] = np.where(np.abs(ball_dir) < 45.0, 100.0, 20.0)
    act[:, 2] = 100.0
    act[:, 3] = (goal_dir - ball_dir + 180.0) % 360.0 - 180.0
    return act


def _observations(rng: np.random.Generator, rows: int) -> np.ndarray:
    low, high = sos_soccer_env.envs.spaces.observation_bounds(False, 140.0)
    obs = rng.uniform(low, high, (rows, 13)).astype(np.float32)
    # Angles on the wrap boundaries and exact multiples, where a modulo goes wrong.
    obs[:8, 1] = [-180, 180, 0, 45, -45, 179.99998, -179.99998, 90]
    obs[:8, 12] = [180, -180, 0, -135, 135, -179.99998, 179.99998, -90]
    return obs


def test_chase_acts_as_the_old_python_bot_bit_for_bit():
    rng = np.random.default_rng(0)
    chase = sos_soccer_env.make_bot("chase")
    for _ in range(20):
        obs = _observations(rng, 200)
        np.testing.assert_array_equal(chase.act(obs), _old_chase(obs))


def test_chase_in_an_env_plays_the_game_the_old_bot_played():
    env = sos_soccer_env.parallel_env(noise=True, start_jitter=1.0)
    obs, _ = env.reset(seed=5)
    chase = sos_soccer_env.make_bot("chase")
    while env.agents:
        home = np.stack([obs[f"home_{i}"] for i in range(11)])
        away = np.stack([obs[f"away_{i}"] for i in range(11)])
        np.testing.assert_array_equal(chase.act(home), _old_chase(home))
        actions = {f"home_{i}": a for i, a in enumerate(chase.act(home))}
        actions |= {f"away_{i}": a for i, a in enumerate(_old_chase(away))}
        obs, *_ = env.step(actions)


def test_still_never_moves():
    obs = _observations(np.random.default_rng(1), 30)
    np.testing.assert_array_equal(sos_soccer_env.make_bot("still").act(obs), np.zeros((30, 4)))


def test_random_is_uniform_over_the_raw_bounds_and_seeded():
    bot = sos_soccer_env.make_bot("random", seed=3)
    obs = np.zeros((11, 13), dtype=np.float32)
    a = np.concatenate([bot.act(obs) for _ in range(2000)])
    low = np.array([-100, -180, 0, -180], dtype=np.float32)
    high = np.array([100, 180, 100, 180], dtype=np.float32)
    assert (a >= low).all() and (a < high).all()
    # Uniform: mean at the centre, variance (high - low)^2 / 12, within 5 standard errors.
    n = len(a)
    width = high - low
    assert np.all(np.abs(a.mean(0) - (low + high) / 2) < 5 * width / np.sqrt(12 * n))
    np.testing.assert_allclose(a.var(0), width**2 / 12, rtol=0.05)
    bot.reset(seed=3)
    again = np.concatenate([bot.act(obs) for _ in range(2000)])
    np.testing.assert_array_equal(a, again)
    bot.reset(seed=4)
    assert not np.array_equal(bot.act(obs), a[:11])


def test_normalized_bots_convert_units():
    rng = np.random.default_rng(2)
    raw = _observations(rng, 11)
    obs = sos_soccer_env.envs.spaces.normalize_observation(raw, 140.0)
    chase = sos_soccer_env.make_bot("chase", normalize=True)
    want = np.clip(_old_chase(raw) / [100, 180, 50, 180] - [0, 0, 1, 0], -1, 1)
    np.testing.assert_allclose(chase.act(obs), want, atol=1e-6)


def test_the_ladder_against_still_and_chase():
    """positional and passing beat chase and both score against still (noise, 1 m jitter)."""
    options = {"noise": True, "start_jitter": 1.0}
    for name in ("positional", "passing"):
        wins, goals = 0, 0
        for seed in range(4):
            for bot_home in (True, False):
                bot, chase = sos_soccer_env.make_bot(name), sos_soccer_env.make_bot("chase")
                home, away = (bot, chase) if bot_home else (chase, bot)
                info = play_game(home, away, seed=seed, **options)
                side = "home" if bot_home else "away"
                wins += info["fitness"][side] > info["fitness"]["away" if bot_home else "home"]
                still = sos_soccer_env.make_bot("still")
                goals += play_game(sos_soccer_env.make_bot(name), still, seed=seed, **options)[
                    "score"
                ]["home"]
        assert wins >= 6, f"{name} won {wins} of 8 against chase"
        assert goals >= 4, f"{name} scored {goals} in 4 games against still"


def test_unknown_bots_list_the_ladder():
    with pytest.raises(ValueError, match="still, random, chase, positional, passing"):
        sos_soccer_env.make_bot("goalie")


def test_team_env_takes_every_bot_by_name():
    for name in sos_soccer_env.BOTS:
        env = sos_soccer_env.SoccerTeamEnv(opponent=name, max_cycles=20)
        env.reset(seed=0)
        for _ in range(20):
            env.step(env.action_space.sample())

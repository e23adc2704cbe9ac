"""The vector env: many matches per call, Gymnasium 1.x autoreset."""

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import sos_soccer_env


def run(env, steps, seed=5):
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(0)
    out = [obs]
    for _ in range(steps):
        actions = rng.uniform(-100, 100, env.action_space.shape).astype(np.float32)
        actions[..., 2] = np.abs(actions[..., 2])
        out.append(env.step(actions))
    return out


def test_shapes_and_spaces():
    env = sos_soccer_env.vector_env(4, players_per_team=3)
    obs, infos = env.reset(seed=1)
    assert obs.shape == (4, 6, 13) and obs.dtype == np.float32
    assert env.single_action_space.shape == (6, 4)
    assert env.action_space.shape == (4, 6, 4)
    assert env.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, rew, term, trunc, infos = env.step(env.action_space.sample())
    assert rew.shape == (4, 6) and term.shape == trunc.shape == (4,)
    assert env.observation_space.contains(obs)


def test_matches_equal_the_parallel_env():
    vec = sos_soccer_env.vector_env(3, noise=True, max_cycles=40)
    obs, _ = vec.reset(seed=[10, 11, 12])
    par = sos_soccer_env.parallel_env(noise=True, max_cycles=40)
    pobs, _ = par.reset(seed=11)
    np.testing.assert_array_equal(obs[1], np.stack([pobs[a] for a in par.possible_agents]))
    rng = np.random.default_rng(1)
    for _ in range(40):
        actions = rng.uniform(-50, 50, vec.action_space.shape).astype(np.float32)
        obs, rew, term, _, _ = vec.step(actions)
        pobs, prew, pterm, _, _ = par.step(dict(zip(par.possible_agents, actions[1])))
        np.testing.assert_array_equal(obs[1], np.stack([pobs[a] for a in par.possible_agents]))
        np.testing.assert_array_equal(rew[1], [prew[a] for a in par.possible_agents])
    assert term.all() and all(pterm.values())


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
def test_autoreset(mode):
    env = sos_soccer_env.vector_env(2, autoreset_mode=mode, max_cycles=3, players_per_team=2)
    env.reset(seed=0)
    zeros = np.zeros(env.action_space.shape, np.float32)
    results = [env.step(zeros) for _ in range(5)]
    terms = [r[2][0] for r in results]
    assert terms == [False, False, True, False, False]
    ended = results[2][4]
    assert ended["_game"].all()
    assert ended["game"]["cycles"][0] == 3
    assert ended["game"]["score"].shape == (2, 2)
    if mode == "next_step":
        # The step after the end is the reset: reward 0, first observation of the next game.
        assert (results[3][1] == 0).all()
        assert "final_obs" not in ended
    else:
        assert ended["_final_obs"].all() and ended["final_obs"].shape == (2, 4, 13)


def test_deterministic_including_autoresets():
    a = run(sos_soccer_env.vector_env(3, noise=True, start_jitter=1.0, max_cycles=30), 100)
    b = run(sos_soccer_env.vector_env(3, noise=True, start_jitter=1.0, max_cycles=30), 100)
    np.testing.assert_array_equal(a[0], b[0])
    for x, y in zip(a[1:], b[1:]):
        for u, v in zip(x[:4], y[:4]):
            np.testing.assert_array_equal(u, v)


def test_copy_false_reuses_buffers_and_bad_input():
    env = sos_soccer_env.vector_env(2, copy=False)
    obs1, _ = env.reset(seed=0)
    obs2, *_ = env.step(np.zeros(env.action_space.shape, np.float32))
    assert obs1 is obs2
    with pytest.raises(ValueError, match=r"expected \(2, 22, 4\)"):
        env.step(np.zeros((2, 22, 3)))
    bad = np.zeros(env.action_space.shape, np.float32)
    bad[1, 12, 0] = np.nan
    before = obs2.copy()
    with pytest.raises(ValueError, match="match 1 of the batch.*away_1 index 0"):
        env.step(bad)
    np.testing.assert_array_equal(env._obs, before)
    with pytest.raises(ValueError, match="num_envs must be an int >= 1"):
        sos_soccer_env.vector_env(0)
    with pytest.raises(ValueError, match="autoreset_mode 'disabled'"):
        sos_soccer_env.vector_env(1, autoreset_mode="disabled")
    with pytest.raises(ValueError, match="seed list has 1 seeds, expected 2"):
        env.reset(seed=[1])


# -- Gymnasium's vector wrappers -------------------------------------------------------------


def test_gymnasium_vector_wrappers_refuse_the_match_batch_with_a_clear_message():
    # The match batch has a reward per player, not one per sub-env: not a VectorEnv.
    from gymnasium.vector import VectorEnv
    from gymnasium.wrappers.vector import NormalizeReward, RecordEpisodeStatistics

    env = sos_soccer_env.vector_env(2, players_per_team=2)
    assert not isinstance(env, VectorEnv)
    for wrapper in (RecordEpisodeStatistics, NormalizeReward):
        with pytest.raises(TypeError, match="Expected env to be a `gymnasium.vector.VectorEnv`"):
            wrapper(env)


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
def test_the_agent_vector_env_works_under_record_episode_statistics_and_normalize_reward(mode):
    from gymnasium.vector import VectorEnv
    from gymnasium.wrappers.vector import NormalizeReward, RecordEpisodeStatistics

    matches, n, cycles = 3, 2, 6
    raw = sos_soccer_env.agent_vector_env(
        matches, autoreset_mode=mode, players_per_team=n, max_cycles=cycles, reward_mode="goals"
    )
    assert isinstance(raw, VectorEnv) and raw.num_envs == matches * 2 * n
    assert raw.single_observation_space.shape == (13,) and raw.action_space.shape == (12, 4)
    env = NormalizeReward(RecordEpisodeStatistics(raw))
    obs, infos = env.reset(seed=0)
    assert obs.shape == (12, 13) and infos == {}
    chase = sos_soccer_env.make_bot("chase")
    returns = np.zeros(raw.num_envs)
    for _ in range(cycles):
        actions = np.concatenate([chase.act(o) for o in obs.reshape(matches, 2 * n, 13)])
        obs, rewards, terminated, truncated, infos = env.step(actions)
        assert rewards.shape == terminated.shape == truncated.shape == (raw.num_envs,)
        returns += raw.matches._rewards.reshape(-1)  # the unscaled rewards of this step
    assert terminated.all() and not truncated.any()
    # RecordEpisodeStatistics' own "episode" key: one entry per sub-env, no collision.
    assert infos["_episode"].all()
    np.testing.assert_array_equal(infos["episode"]["l"], np.full(raw.num_envs, cycles))
    np.testing.assert_allclose(infos["episode"]["r"], returns)
    if mode == "same_step":
        assert infos["final_obs"].shape == (12, 13) and infos["_final_obs"].all()


def test_reset_mask_resets_only_the_masked_matches():
    env = sos_soccer_env.vector_env(3, players_per_team=2, max_cycles=20)
    env.reset(seed=1)
    dash = np.zeros(env.action_space.shape, np.float32)
    dash[..., 0] = 100
    for _ in range(4):
        obs, *_ = env.step(dash)
    fresh, _ = env.reset(seed=1, options={"reset_mask": np.array([False, True, False])})
    start, _ = sos_soccer_env.vector_env(3, players_per_team=2, max_cycles=20).reset(seed=1)
    np.testing.assert_array_equal(fresh[1], start[1])  # match 1 starts over (seed 1 + 1)
    np.testing.assert_array_equal(fresh[[0, 2]], obs[[0, 2]])  # the others play on
    assert [env._batch.cycle(i) for i in range(3)] == [4, 0, 4]
    with pytest.raises(ValueError, match=r"reset_mask must be a bool array of shape \(3,\)"):
        env.reset(options={"reset_mask": [1, 0, 0]})
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"mask": None})
    agents = sos_soccer_env.agent_vector_env(2, players_per_team=1)
    agents.reset(seed=0)
    agents.reset(options={"reset_mask": np.array([True, True, False, False])})
    with pytest.raises(ValueError, match="only some players of match 1"):
        agents.reset(options={"reset_mask": np.array([True, True, False, True])})

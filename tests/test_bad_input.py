"""Every bad call is a clear ValueError and leaves the match as it was."""

import numpy as np
import pytest

import sos_soccer_env


@pytest.fixture
def env():
    e = sos_soccer_env.parallel_env(players_per_team=2, max_cycles=5, noise=True)
    e.reset(seed=9)
    return e


def zeros(env):
    return {a: np.zeros(4, np.float32) for a in env.agents}


def snapshot(env):
    return env.state().copy(), env.result()


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda a: a.pop("away_1"), r"missing for agent\(s\) \['away_1'\]"),
        (lambda a: a.update(home_7=np.zeros(4)), r"unknown agent 'home_7'"),
        (lambda a: a.update(goalie=np.zeros(4)), r"unknown agent 'goalie'"),
        (
            lambda a: a.update(home_0=np.zeros(3)),
            r"agent 'home_0' has shape \(3,\), expected \(4,\)",
        ),
        (lambda a: a.update(home_1=np.zeros((2, 4))), r"agent 'home_1' has shape \(2, 4\)"),
        (lambda a: a.update(home_1=1.0), r"agent 'home_1' has shape \(\), expected \(4,\)"),
        (lambda a: a.update(away_0=np.array([0, np.nan, 0, 0])), r"agent away_0 index 1 \(turn\)"),
        (
            lambda a: a.update(home_1=np.array([0, 0, np.inf, 0])),
            r"agent home_1 index 2 \(kick_power\)",
        ),
    ],
)
def test_bad_actions_rejected_and_match_unchanged(env, mutate, message):
    env.step(zeros(env))
    before = snapshot(env)
    actions = zeros(env)
    mutate(actions)
    with pytest.raises(ValueError, match=message):
        env.step(actions)
    after = snapshot(env)
    np.testing.assert_array_equal(before[0], after[0])
    assert before[1] == after[1]
    env.step(zeros(env))  # the next valid step works
    assert env.result()["cycles"] == 2


def test_huge_finite_actions_are_clamped(env):
    obs, *_ = env.step({a: np.array([1e30, -1e30, 1e30, 1e30], np.float32) for a in env.agents})
    for a, o in obs.items():
        assert env.observation_space(a).contains(o)


def test_step_after_final_whistle_and_before_reset():
    env = sos_soccer_env.parallel_env(max_cycles=2)
    with pytest.raises(ValueError, match="before reset"):
        env.step({})
    env.reset(seed=0)
    env.step(zeros(env))
    env.step(zeros(env))
    with pytest.raises(ValueError, match="game is over"):
        env.step({a: np.zeros(4) for a in env.possible_agents})
    env.reset(seed=0)
    env.step(zeros(env))


@pytest.mark.parametrize(
    "options, message",
    [
        ({"players_per_team": 0}, r"players_per_team.*1\.\.=30"),
        ({"players_per_team": 31}, r"players_per_team.*1\.\.=30"),
        ({"players_per_team": 2.5}, r"'players_per_team' must be int"),
        ({"max_cycles": 0}, r"max_cycles.*1\.\.=100000"),
        ({"reward_mode": "wins"}, r"'reward_mode' must be one of 'fitness', 'zero_sum', 'goals'"),
        ({"normalize": 1}, r"'normalize' must be bool"),
        ({"start_jitter": -1.0}, r"start_jitter.*\[0, 1000\]"),
        ({"max_cyles": 10}, r"unknown option 'max_cyles'; allowed: .*max_cycles"),
        ({"physics": {"ball_decay": 2.0}}, r"physics\.ball_decay.*\[0, 1\]"),
        ({"physics": {"ball_dekay": 0.9}}, r"unknown physics setting\(s\) \['ball_dekay'\]"),
        ({"fitness": {"goal_weight": 0}}, r"fitness\.goal_weight"),
    ],
)
def test_bad_options_name_the_option(options, message):
    with pytest.raises(ValueError, match=message):
        sos_soccer_env.parallel_env(**options)


def test_bad_render_mode():
    with pytest.raises(ValueError, match="render_mode 'video' is not supported"):
        sos_soccer_env.parallel_env(render_mode="video")


def test_batch_states_into_writes_each_matchs_state_and_refuses_a_wrong_buffer():
    import json

    from sos_soccer_env import _core

    batch = _core.Batch('{"start_jitter": 1.0}', [3, 4, 5])
    rng = np.random.default_rng(0)
    obs, rew = np.zeros((3, 22, 13), np.float32), np.zeros((3, 22), np.float32)
    over = np.zeros(3, bool)
    for _ in range(20):
        batch.step(rng.uniform(-50, 50, (3, 22, 4)).astype(np.float32), obs, rew, over)
    out = np.zeros((3, 22 * 5 + 4), np.float32)
    batch.states_into(out)
    for i in range(3):  # the JSON state of each match, an independent read of the same state
        s = json.loads(batch.state_json(i))
        players = [[*p["pos"], *p["vel"], p["dir"]] for p in s["players"]]
        ball = [*s["ball"]["pos"], *s["ball"]["vel"]]
        np.testing.assert_array_equal(out[i], np.array(sum(players, []) + ball, np.float32))
    before = out.copy()
    with pytest.raises(ValueError, match=r"expected 342 \(3 matches x 114\)"):
        batch.states_into(np.zeros((2, 114), np.float32))
    with pytest.raises(ValueError, match="C-contiguous"):
        batch.states_into(np.zeros((3, 228), np.float32)[:, ::2])
    np.testing.assert_array_equal(out, before)


def test_raw_rust_batch_errors_are_value_errors():
    from sos_soccer_env import _core

    batch = _core.Batch("{}", [1, 2])
    obs = np.zeros((2, 22, 13), np.float32)
    rew = np.zeros((2, 22), np.float32)
    over = np.zeros(2, bool)
    with pytest.raises(ValueError, match="expected 176"):
        batch.step(np.zeros((2, 22, 3), np.float32), obs, rew, over)
    with pytest.raises(ValueError, match="C-contiguous"):
        batch.step(np.zeros((2, 22, 8), np.float32)[:, :, ::2], obs, rew, over)
    with pytest.raises(ValueError, match="out of range"):
        batch.result_json(5)
    with pytest.raises(ValueError, match="at least one match"):
        _core.Batch("{}", [])
    with pytest.raises(ValueError, match="unknown field"):
        _core.Batch('{"bogus": 1}', [0])

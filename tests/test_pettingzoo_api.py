"""PettingZoo's own conformance tests on the parallel and AEC views."""

import os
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
    assert infos["home_4"] == {"team": 0, "score": (0, 0), "fitness": (0.0, 0.0), "cycles": 0}
    assert infos["away_0"]["team"] == 1
    for agent, o in obs.items():
        assert env.observation_space(agent).contains(o)
    state = env.state()
    assert state.shape == env.state_space.shape == (22 * 5 + 7,)


# Start formations by hand from docs/envs.md ("Formation"): player 0 keeps goal at (-50, 0) from two
# players up; the others stand in lines of at most four from the back, between x = -40
# and x = -8 (a single line at x = -20), each line spread over y in [-28, 28] at the
# centres of equal slots (a line of k: y = -28 + 56 (j + 0.5) / k).
HOME_FORMATIONS = {
    1: [(-20, 0)],
    2: [(-50, 0), (-20, 0)],
    3: [(-50, 0), (-20, -14), (-20, 14)],
    5: [(-50, 0), (-20, -21), (-20, -7), (-20, 7), (-20, 21)],
    6: [(-50, 0), (-40, -21), (-40, -7), (-40, 7), (-40, 21), (-8, 0)],
    11: [(-50, 0)] + [(x, y) for x in (-40, -24) for y in (-21, -7, 7, 21)] + [(-8, -14), (-8, 14)],
}


def readme_formation(n):
    """The formation rule of docs/envs.md written out again, for sizes without a hand table."""
    spots = [(-50.0, 0.0)] if n >= 2 else []
    outfield = n - len(spots)
    lines = [min(4, outfield - 4 * k) for k in range(-(-outfield // 4))]
    for line, size in enumerate(lines):
        x = -20.0 if len(lines) == 1 else -40.0 + 32.0 * line / (len(lines) - 1)
        spots += [(x, -28.0 + 56.0 * (j + 0.5) / size) for j in range(size)]
    return spots


def test_readme_formation_matches_the_hand_tables():
    for n, table in HOME_FORMATIONS.items():
        np.testing.assert_allclose(readme_formation(n), table, atol=1e-9)


# The first observation of home_0 (away_0 sees the same, mirrored), by hand.
# Team of 1: home_0 at (-20, 0) facing +x; ball 20 m straight ahead; away_0 at (20, 0)
# straight ahead in opponent sector 2 at 40 m; the border ahead at x = 52.5 (72.5 m);
# own goal 32.5 m, opponent goal 72.5 m straight ahead.
# Team of 2: home_0 in goal at (-50, 0): ball 50 m; home_1 at (-20, 0), 30 m ahead;
# the nearer opponent away_1 at (20, 0), 70 m; border 102.5 m; goals 2.5 and 102.5 m.
START_OBSERVATION = {
    1: [20, 0, 140, 140, 140, 140, 40, 140, 1, 72.5, 32.5, 72.5, 0],
    2: [50, 0, 140, 30, 140, 140, 70, 140, 1, 102.5, 2.5, 102.5, 0],
}


@pytest.mark.parametrize("n", [1, 2, 3, 5, 6, 11, 30])
def test_team_sizes(n):
    # The paper's game, named explicitly: no start jitter, no noise.
    env = sos_soccer_env.parallel_env(
        players_per_team=n, max_cycles=3, start_jitter=0.0, noise=False
    )
    names = [f"home_{i}" for i in range(n)] + [f"away_{i}" for i in range(n)]
    assert env.possible_agents == names
    for agent in names:
        assert env.observation_space(agent).shape == (13,)
        assert env.action_space(agent).shape == (4,)
    obs, infos = env.reset(seed=0)
    assert env.agents == names and list(obs) == names and list(infos) == names
    for agent in names:
        assert obs[agent].shape == (13,) and obs[agent].dtype == np.float32
        assert infos[agent]["team"] == ("home", "away").index(agent.split("_")[0])

    # state(): (x, y, vx, vy, dir) per player, ball (x, y, vx, vy), cycle, home and away score.
    state = env.state()
    assert state.shape == (2 * n * 5 + 7,)
    players = state[: 2 * n * 5].reshape(2 * n, 5)
    home_spots = np.array(HOME_FORMATIONS.get(n) or readme_formation(n), dtype=np.float64)
    np.testing.assert_allclose(players[:n, :2], home_spots, atol=1e-4)
    np.testing.assert_allclose(players[n:, :2], -home_spots, atol=1e-4)  # away mirrored
    np.testing.assert_array_equal(players[:, 2:4], 0.0)
    np.testing.assert_array_equal(players[:n, 4], 0.0)  # home faces +x
    np.testing.assert_array_equal(players[n:, 4], -180.0)  # away faces -x
    np.testing.assert_array_equal(state[2 * n * 5 :], [0, 0, 0, 0, 0, 0, 0])

    # Every player's distances to the ball (at the centre spot) and to both goals.
    home_goal, away_goal = np.array([-52.5, 0.0]), np.array([52.5, 0.0])
    for i, agent in enumerate(names):
        pos = players[i, :2].astype(np.float64)
        own, other = (home_goal, away_goal) if i < n else (away_goal, home_goal)
        assert obs[agent][0] == pytest.approx(np.hypot(*pos), abs=1e-3)
        assert obs[agent][10] == pytest.approx(np.hypot(*(pos - own)), abs=1e-3)
        assert obs[agent][11] == pytest.approx(np.hypot(*(pos - other)), abs=1e-3)
    for k in range(n):  # mirrored twins see the same
        np.testing.assert_allclose(obs[f"home_{k}"], obs[f"away_{k}"], atol=1e-3)
    if n in START_OBSERVATION:
        np.testing.assert_allclose(obs["home_0"], START_OBSERVATION[n], atol=1e-3)

    # Everyone dashes at full power for three cycles, along the body (home +x, away -x):
    # each cycle moves by v = 0.4 v_before + 100 x 0.006, so 0.6, 0.84 and 0.936 m, 2.376 m
    # in all, and 0.4 x 0.936 m/cycle is left. No guideline is sampled before cycle 10, so
    # every reward is 0; the final whistle is a termination, not a truncation.
    dash = np.array([100, 0, 0, 0], dtype=np.float32)
    for cycle in (1, 2, 3):
        obs, rewards, terms, truncs, infos = env.step({a: dash for a in env.agents})
        assert list(obs) == list(rewards) == list(terms) == list(truncs) == names
        assert all(r == 0.0 for r in rewards.values())
        assert all(t == (cycle == 3) for t in terms.values())
        assert not any(truncs.values())
    assert env.agents == []
    assert infos["home_0"]["cycles"] == 3 and infos["away_0"]["team"] == 1
    moved = env.state()[: 2 * n * 5].reshape(2 * n, 5)
    np.testing.assert_allclose(moved[:n, 0] - home_spots[:, 0], 2.376, atol=1e-4)
    np.testing.assert_allclose(moved[n:, 0] + home_spots[:, 0], -2.376, atol=1e-4)
    np.testing.assert_allclose(moved[:, 1] - players[:, 1], 0.0, atol=1e-4)
    np.testing.assert_allclose(moved[:n, 2], 0.4 * 0.936, atol=1e-5)
    np.testing.assert_allclose(moved[n:, 2], -0.4 * 0.936, atol=1e-5)
    assert env.state()[-3] == 3


def test_space_methods_keep_no_env_alive_and_follow_the_dicts():
    import gc
    import weakref

    env = sos_soccer_env.parallel_env(players_per_team=2)
    env.observation_space("home_0")
    env.action_space("away_1")
    ref = weakref.ref(env)
    del env
    gc.collect()
    assert ref() is None, "a cache on the space methods keeps every env alive"
    env = sos_soccer_env.parallel_env(players_per_team=2)
    before = env.observation_space("home_1")
    env.max_cycles = 50
    for a in env.possible_agents:
        assert env.observation_space(a) is env.observation_spaces[a]
        assert env.action_space(a) is env.action_spaces[a]
    assert env.observation_space("home_1") is before, "the setter keeps the (seeded) spaces"


def test_seeds_matter_by_default_and_the_papers_game_is_one_option_away():
    env = sos_soccer_env.parallel_env()
    a, _ = env.reset(seed=123)
    b, _ = env.reset(seed=124)
    assert not np.array_equal(a["home_3"], b["home_3"]), "seeds 123 and 124 start alike"
    assert env.config["start_jitter"] == 1.0 and env.config["noise"] is False
    paper = sos_soccer_env.parallel_env(start_jitter=0.0)
    a, _ = paper.reset(seed=123)
    b, _ = paper.reset(seed=124)
    np.testing.assert_array_equal(a["home_3"], b["home_3"])
    # The other envs share the default.
    team = sos_soccer_env.SoccerTeamEnv(opponent="still")
    assert not np.array_equal(team.reset(seed=123)[0], team.reset(seed=124)[0])
    vec = sos_soccer_env.vector_env(1)
    assert not np.array_equal(vec.reset(seed=123)[0], vec.reset(seed=124)[0])


def test_infos_are_numbers_and_arrays_that_stack_every_step():
    # What tensor libraries (TorchRL's PettingZooWrapper) need: the same keys every
    # step, each a number or a fixed-shape numeric array.
    env = sos_soccer_env.parallel_env(players_per_team=2, max_cycles=5)
    _, infos = env.reset(seed=0)
    keys = {a: set(infos[a]) for a in infos}
    steps = [infos]
    while env.agents:
        *_, infos = env.step({a: env.action_space(a).sample() for a in env.agents})
        steps.append(infos)
    for agent in env.possible_agents:
        for info in steps:
            assert set(info[agent]) == keys[agent]
            for key, value in info[agent].items():
                array = np.asarray(value)
                assert array.dtype.kind in "biuf", (agent, key, value)
        stacked = {k: np.stack([np.asarray(s[agent][k]) for s in steps]) for k in keys[agent]}
        assert stacked["score"].shape == (6, 2) and stacked["cycles"].tolist() == list(range(6))


def _plain_numbers(info: dict) -> bool:
    """Every value an int, a float or a tuple of them: what compares with ==."""
    kinds = (int, float)
    return all(isinstance(v, kinds)
               or (isinstance(v, tuple) and all(isinstance(x, kinds) for x in v))
               for v in info.values())  # fmt: skip


def test_infos_compare_with_equality_in_every_view():
    """Determinism checks compare infos with == (older PettingZoo seed tests, RLlib,
    users' own): numpy arrays in them made that raise "the truth value of an array ...
    is ambiguous". Two games on one seed with the same actions give equal infos."""
    import gymnasium as gym

    def parallel_infos():
        env = sos_soccer_env.parallel_env(players_per_team=2, max_cycles=4, noise=True)
        _, infos = env.reset(seed=5)
        steps = [infos]
        while env.agents:
            *_, infos = env.step({a: np.full(4, 50.0, np.float32) for a in env.agents})
            steps.append(infos)
        return steps

    first, second = parallel_infos(), parallel_infos()
    assert first == second
    assert all(_plain_numbers(info) for step in first for info in step.values())
    aec = sos_soccer_env.env(players_per_team=2, max_cycles=2)
    aec.reset(seed=1)
    for agent in aec.agent_iter():
        *_, termination, truncation, info = aec.last()
        assert _plain_numbers(info) and info == dict(info)
        aec.step(None if termination or truncation else aec.action_space(agent).sample())
    team = gym.make("sos_soccer_env/Team-v0", opponent="chase", max_cycles=2)
    _, info = team.reset(seed=2)
    _, _, _, _, last = team.step(team.action_space.sample())
    assert _plain_numbers(info) and _plain_numbers(last) and set(info) == set(last)


def test_render_accepts_and_ignores_an_old_style_mode():
    """RLlib's ParallelPettingZooEnv.render() calls render(mode); the env's own
    render_mode decides what is drawn."""
    import gymnasium as gym

    env = sos_soccer_env.parallel_env(render_mode="rgb_array")
    env.reset(seed=0)
    assert np.array_equal(env.render("human"), env.render())
    team = gym.make("sos_soccer_env/Team-v0", render_mode="rgb_array").unwrapped
    team.reset(seed=0)
    assert team.render("rgb_array").shape == env.render().shape
    assert sos_soccer_env.parallel_env().render("rgb_array") is None  # no render mode


def test_gymnasium_check_env_passes_with_its_determinism_checks():
    import warnings

    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env

    env = gym.make("sos_soccer_env/Team-v0", opponent="chase", max_cycles=20).unwrapped
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        # Reset and step determinism, the spaces. Its render check would open a pygame
        # window for render_mode="human" (tests/test_render.py draws both modes), after
        # which importing torch in the same process crashes; render(mode) is checked above.
        check_env(env, skip_render_check=True)
    # The checker reports a problem it does not raise on as a UserWarning of gymnasium.
    assert not [str(w.message) for w in caught if issubclass(w.category, UserWarning)]


def test_torchrl_pettingzoo_wrapper_rolls_out():
    # TorchRL is in the 'rl' extra, which CI installs: there a missing one fails.
    if os.environ.get("CI"):
        import torchrl
    else:
        torchrl = pytest.importorskip("torchrl")
    from torchrl.envs.libs.pettingzoo import PettingZooWrapper
    from torchrl.envs.utils import check_env_specs

    del torchrl
    env = PettingZooWrapper(
        sos_soccer_env.parallel_env(players_per_team=2, max_cycles=8), use_mask=True
    )
    check_env_specs(env)
    rollout = env.rollout(8)
    assert rollout.batch_size[0] == 8

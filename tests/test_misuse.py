"""Misuse of the envs (issue 15): every rejected call is a ValueError or RuntimeError that
names what was wrong, and it changes nothing: the game (or the seed generator) after it
is the game of a twin env that never saw the call."""

from __future__ import annotations

import functools
import json
import sys
import threading
import time

import numpy as np
import pytest

import sos_soccer_env
from sos_soccer_env.envs.config import build_config

OPTS = {"players_per_team": 2, "max_cycles": 40}


def dash(n: int = 2) -> dict[str, np.ndarray]:
    agents = [f"home_{i}" for i in range(n)] + [f"away_{i}" for i in range(n)]
    return {a: np.array([60.0, 10.0 * k, 20.0, 5.0], np.float32) for k, a in enumerate(agents)}


# -- the AEC env ---------------------------------------------------------------------------


def play_aec(env, cycles: int) -> list:
    """Steps every agent with its `dash()` action for `cycles` cycles; returns the states."""
    actions = dash()
    states = []
    for _ in range(cycles * len(env.possible_agents)):
        env.step(actions[env.agent_selection])
        states.append(env.unwrapped.state().tolist())
    return states


@pytest.mark.parametrize(
    "bad",
    [None, "dash", [1.0, 2.0], [np.nan, 0, 0, 0], np.zeros((2, 4)), {"dash": 1}],
    ids=["None", "str", "short", "nan", "2d", "dict"],
)
def test_aec_bad_action_for_a_live_agent_is_rejected_and_changes_nothing(bad):
    env = sos_soccer_env.env(**OPTS)
    twin = sos_soccer_env.env(**OPTS)
    env.reset(seed=3)
    twin.reset(seed=3)
    play_aec(env, 1)
    play_aec(twin, 1)
    agent = env.agent_selection
    with pytest.raises(ValueError, match=f"action of agent '?{agent}'?"):
        env.step(bad)
    assert env.agent_selection == agent
    # Later valid steps work and the game is the twin's, which never saw the bad call.
    assert play_aec(env, 5) == play_aec(twin, 5)


def test_aec_none_is_still_the_action_of_a_done_agent():
    env = sos_soccer_env.env(players_per_team=1, max_cycles=2)
    env.reset(seed=0)
    for _agent in env.agent_iter():
        _, _, term, trunc, _ = env.last()
        env.step(None if term or trunc else np.zeros(4, np.float32))
    assert env.agents == []


# -- seeds ---------------------------------------------------------------------------------

BAD_SEEDS = [[1, 2, 3], -1, 1.5, True, np.bool_(False), 2**64, "7", np.float64(3.0), (1,)]


def make_envs():
    return {
        "parallel": lambda: sos_soccer_env.parallel_env(**OPTS),
        "aec": lambda: sos_soccer_env.env(**OPTS),
        "team": lambda: sos_soccer_env.SoccerTeamEnv(opponent="random", **OPTS),
    }


def unseeded_reset_state(env) -> list:
    """The state after a reset without a seed: drawn from the env's seed generator."""
    env.reset()
    base = getattr(env, "unwrapped", env)
    if hasattr(base, "state"):
        return base.state().tolist()
    return base._batch.state_json(0)


@pytest.mark.parametrize("kind", ["parallel", "aec", "team"])
@pytest.mark.parametrize("seed", BAD_SEEDS, ids=repr)
def test_rejected_reset_seed_names_seed_and_leaves_the_generator(kind, seed):
    env = make_envs()[kind]()
    twin = make_envs()[kind]()
    env.reset(seed=11)
    twin.reset(seed=11)
    with pytest.raises(ValueError, match=r"seed must be None or an int in 0\.\.2\*\*64-1"):
        env.reset(seed=seed)
    # The generator is the twin's: the next unseeded reset starts the same game.
    assert unseeded_reset_state(env) == unseeded_reset_state(twin)


@pytest.mark.parametrize("seed", [0, 2**64 - 1, np.int64(5), np.uint64(2**64 - 1)], ids=repr)
def test_every_64_bit_seed_is_accepted(seed):
    env = sos_soccer_env.parallel_env(**OPTS)
    env.reset(seed=seed)
    assert env.seed_used == int(seed)


def test_vector_env_seed_checks():
    venv = sos_soccer_env.vector_env(2, **OPTS)
    for bad in ([1, -1], [1, None], [1, 2, 3], -3, 1.0, True):
        with pytest.raises(ValueError, match="seed"):
            venv.reset(seed=bad)
    obs, _ = venv.reset(seed=np.array([1, 2], np.int64))
    other, _ = sos_soccer_env.vector_env(2, **OPTS).reset(seed=[1, 2])
    np.testing.assert_array_equal(obs, other)


# -- numpy scalars in configs --------------------------------------------------------------


def test_numpy_scalars_in_config_sections_are_plain_numbers():
    config = build_config(
        noise=np.bool_(True),
        start_jitter=np.float32(0.5),
        players_per_team=np.int64(3),
        field={"length": np.float32(90.0), "width": np.float64(60.0)},
        physics={"player_decay": np.float32(0.5)},
        fitness={"coverage_every": np.int64(5), "goal_weight": np.float32(1000.0)},
    )
    assert config["noise"] is True
    assert config["players_per_team"] == 3 and type(config["players_per_team"]) is int
    assert config["field"]["length"] == 90.0 and type(config["field"]["length"]) is float
    assert config["physics"]["player_decay"] == pytest.approx(0.5)
    assert config["fitness"]["coverage_every"] == 5
    # The same config from plain numbers plays the same game.
    a = sos_soccer_env.parallel_env(**config)
    b = sos_soccer_env.parallel_env(
        noise=True,
        start_jitter=0.5,
        players_per_team=3,
        field={"length": 90.0, "width": 60.0},
        physics={"player_decay": 0.5},
        fitness={"coverage_every": 5, "goal_weight": 1000.0},
    )
    a.reset(seed=1)
    b.reset(seed=1)
    assert json.dumps(a.config, sort_keys=True) == json.dumps(b.config, sort_keys=True)
    actions = dash(3)
    for _ in range(5):
        a.step(actions)
        b.step(actions)
    np.testing.assert_array_equal(a.state(), b.state())


@pytest.mark.parametrize(
    "options, message",
    [
        ({"field": {"length": "90"}}, r"field\['length'\] must be float"),
        ({"physics": {"player_decay": [0.5]}}, r"physics\['player_decay'\] must be float"),
        ({"fitness": {"coverage_every": 2.5}}, r"fitness\['coverage_every'\] must be int"),
        ({"fitness": {"coverage_every": np.bool_(True)}}, r"coverage_every'\] must be int"),
        ({"noise": np.int64(1)}, r"'noise' must be bool"),
        ({"players_per_team": np.float32(3)}, r"'players_per_team' must be int"),
    ],
)
def test_wrong_types_in_sections_name_the_option(options, message):
    with pytest.raises(ValueError, match=message):
        build_config(**options)


# -- threads -------------------------------------------------------------------------------

THREAD_ERROR = "being stepped by another thread; envs are not thread-safe"


@pytest.fixture(autouse=True)
def switch_threads_often():
    """Threads take turns every few microseconds, so they meet inside a step."""
    before = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    yield
    sys.setswitchinterval(before)


def hammer(step_valid, step_bad, steps: int) -> tuple[int, list[str]]:
    """Runs `step_valid` `steps` times in one thread while another thread keeps calling
    `step_bad` (NaN actions). Returns how many valid steps went through and every error
    either thread saw that was not the named thread error (or the NaN's own, for the
    bad thread); fails unless the threads did collide."""
    done = threading.Event()
    wrong: list[str] = []
    accepted_bad: list[int] = []
    collisions: list[int] = []
    started = threading.Event()

    def bad_thread():
        while not done.is_set():
            started.set()
            try:
                step_bad()
                accepted_bad.append(1)
            except ValueError as err:
                if "must be finite" not in str(err):  # not its own NaN's error
                    wrong.append(f"other thread: {err}")
            except RuntimeError as err:
                if THREAD_ERROR in str(err):
                    collisions.append(1)
                else:
                    wrong.append(f"other thread: {err}")
            time.sleep(0)  # let the valid thread in

    other = threading.Thread(target=bad_thread)
    other.start()
    started.wait()
    ok = 0
    try:
        while ok < steps:
            try:
                step_valid()
                ok += 1
            except RuntimeError as err:
                if THREAD_ERROR in str(err):
                    collisions.append(1)
                else:
                    wrong.append(str(err))
            except ValueError as err:  # blamed for the other thread's NaN
                wrong.append(str(err))
    finally:
        done.set()
        other.join()
    assert not accepted_bad, f"{len(accepted_bad)} NaN steps of the other thread went through"
    assert collisions or wrong, "the threads never collided: the test tested nothing"
    return ok, wrong


def test_two_threads_on_one_parallel_env_get_a_named_error_and_no_leaked_actions():
    opts = {"players_per_team": 2, "max_cycles": 3000}
    for trial in range(2):
        env = sos_soccer_env.parallel_env(**opts)
        env.reset(seed=trial)
        good = dash()
        nan = {a: np.full(4, np.nan, np.float32) for a in good}
        ok, wrong = hammer(
            functools.partial(env.step, good), functools.partial(env.step, nan), 2000
        )
        assert not wrong, wrong[:3]
        twin = sos_soccer_env.parallel_env(**opts)
        twin.reset(seed=trial)
        for _ in range(ok):
            twin.step(good)
        np.testing.assert_array_equal(env.state(), twin.state())


class RecordingOpponent:
    """The chase bot, noting which thread's step asked it to act (once per step that
    goes through, inside the env's step)."""

    def __init__(self, n: int):
        self.bot = sos_soccer_env.make_bot("chase")
        self.steps: list[int] = []

    def act(self, observations):
        self.steps.append(threading.get_ident())
        return self.bot.act(observations)


def test_two_threads_on_one_team_env_get_a_named_error_and_no_leaked_actions():
    # Both threads step with valid, different actions: the game must be the one their
    # successful steps make in the order they went through, each with its own action.
    opts = {"players_per_team": 11, "max_cycles": 3000}
    opponent = RecordingOpponent(11)
    env = sos_soccer_env.SoccerTeamEnv(opponent=opponent, **opts)
    env.reset(seed=4)
    mine = np.tile(np.array([60.0, 10.0, 20.0, 5.0], np.float32), (11, 1))
    theirs = np.tile(np.array([-40.0, 90.0, 100.0, -30.0], np.float32), (11, 1))
    errors: list[str] = []

    def steps(action, count):
        made = 0
        while made < count:
            try:
                env.step(action)
                made += 1
            except RuntimeError as err:
                if THREAD_ERROR not in str(err):
                    errors.append(str(err))

    other = threading.Thread(target=steps, args=(theirs, 1400))
    other.start()
    steps(mine, 1400)
    other.join()
    assert not errors, errors[:3]
    me = threading.get_ident()
    twin = sos_soccer_env.SoccerTeamEnv(opponent="chase", **opts)
    twin.reset(seed=4)
    for who in opponent.steps:
        twin.step(mine if who == me else theirs)
    assert env._batch.state_json(0) == twin._batch.state_json(0)


def test_vector_env_shared_by_threads_gets_the_named_error():
    venv = sos_soccer_env.vector_env(64, players_per_team=2, max_cycles=3000)
    venv.reset(seed=0)
    good = np.zeros(venv.action_space.shape, np.float32)
    nan = np.full(venv.action_space.shape, np.nan, np.float32)
    _, wrong = hammer(lambda: venv.step(good), lambda: venv.step(nan), 200)
    assert not wrong, wrong[:3]


def test_a_copied_env_has_a_guard_of_its_own():
    import copy
    import pickle

    env = sos_soccer_env.parallel_env(**OPTS)
    env.reset(seed=0)
    with env._guard:  # as if another thread were inside step()
        copy.deepcopy(env).reset(seed=0)
        pickle.loads(pickle.dumps(env)).reset(seed=0)
        with pytest.raises(RuntimeError, match="called again from inside"):
            env.step(dash())

"""Property-based tests (hypothesis): random sequences of valid and invalid calls.

Invariants: observations are finite and inside their spaces, the agent list
is consistent, every invalid call is a ValueError that names what was wrong,
and the env is unchanged and still usable after it.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, precondition, rule

import sos_soccer_env

FLOATS = st.floats(allow_nan=False, allow_infinity=False, width=32)
BAD_VALUES = st.sampled_from([np.nan, np.inf, -np.inf])


class ParallelEnvMachine(RuleBasedStateMachine):
    """Drives one small ParallelEnv through hypothesis-chosen calls."""

    @initialize(
        n=st.integers(1, 4),
        normalize=st.booleans(),
        noise=st.booleans(),
        max_cycles=st.integers(1, 30),
    )
    def build(self, n, normalize, noise, max_cycles):
        self.env = sos_soccer_env.parallel_env(
            players_per_team=n, normalize=normalize, noise=noise, max_cycles=max_cycles
        )
        self.started = False
        self.steps = 0
        self.max_cycles = max_cycles
        self.last_obs = None

    def snapshot(self):
        if not self.started:
            return None
        return self.env.state().tobytes(), self.env.result(), list(self.env.agents)

    def expect_rejected(self, call, match):
        before = self.snapshot()
        with pytest.raises(ValueError, match=match):
            call()
        assert self.snapshot() == before, "a rejected call changed the env"

    @rule(seed=st.integers(0, 2**63 - 1))
    def reset(self, seed):
        obs, infos = self.env.reset(seed=seed)
        self.started = True
        self.steps = 0
        self.last_obs = obs
        assert set(obs) == set(infos) == set(self.env.possible_agents)

    @precondition(lambda self: self.started and self.env.agents)
    @rule(data=st.data())
    def valid_step(self, data):
        actions = {
            a: np.array(data.draw(st.lists(FLOATS, min_size=4, max_size=4)), np.float32)
            for a in self.env.agents
        }
        obs, rew, term, trunc, infos = self.env.step(actions)
        self.steps += 1
        self.last_obs = obs
        assert set(rew) == set(term) == set(trunc) == set(infos) == set(actions)
        assert all(np.isfinite(r) for r in rew.values())
        assert not any(trunc.values())
        over = self.steps >= self.max_cycles
        assert all(t == over for t in term.values())
        assert self.env.agents == ([] if over else self.env.possible_agents)
        if over:
            assert all("score" in i for i in infos.values())

    @precondition(lambda self: self.started and self.env.agents)
    @rule(data=st.data(), bad=BAD_VALUES)
    def non_finite_action(self, data, bad):
        actions = {a: np.zeros(4, np.float32) for a in self.env.agents}
        agent = data.draw(st.sampled_from(self.env.agents))
        index = data.draw(st.integers(0, 3))
        actions[agent][index] = bad
        self.expect_rejected(lambda: self.env.step(actions), f"agent {agent} index {index}")

    @precondition(lambda self: self.started and self.env.agents)
    @rule(data=st.data())
    def wrong_shape_or_type(self, data):
        actions = {a: np.zeros(4, np.float32) for a in self.env.agents}
        agent = data.draw(st.sampled_from(self.env.agents))
        actions[agent] = data.draw(
            st.sampled_from(
                [np.zeros(3), np.zeros(5), np.zeros((2, 2)), 0.5, [1, 2], "dash", None, ["a"] * 4]
            )
        )
        self.expect_rejected(lambda: self.env.step(actions), repr(agent))

    @precondition(lambda self: self.started and self.env.agents)
    @rule(data=st.data())
    def missing_or_unknown_agent(self, data):
        actions = {a: np.zeros(4, np.float32) for a in self.env.agents}
        if data.draw(st.booleans()):
            gone = data.draw(st.sampled_from(self.env.agents))
            del actions[gone]
            match = f"missing for agent.*{gone}"
        else:
            stranger = data.draw(st.sampled_from(["home_99", "away_-1", "ref", ""]))
            actions[stranger] = np.zeros(4)
            match = "unknown agent"
        self.expect_rejected(lambda: self.env.step(actions), match)

    @precondition(lambda self: not self.started or not self.env.agents)
    @rule()
    def step_out_of_order(self):
        match = "before reset" if not self.started else "game is over"
        self.expect_rejected(lambda: self.env.step({}), match)

    @invariant()
    def observations_inside_spaces(self):
        if self.last_obs is None:
            return
        for agent, o in self.last_obs.items():
            assert np.isfinite(o).all()
            assert self.env.observation_space(agent).contains(o), (agent, o)


ParallelEnvMachine.TestCase.settings = settings(
    max_examples=60,
    stateful_step_count=40,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
TestParallelEnvProperties = ParallelEnvMachine.TestCase


@pytest.mark.parametrize("normalize", [False, True])
@given(actions=st.lists(st.lists(FLOATS, min_size=4, max_size=4), min_size=3, max_size=3))
@settings(max_examples=40, deadline=None)
def test_team_env_random_actions_stay_in_space(normalize, actions):
    env = sos_soccer_env.SoccerTeamEnv(players_per_team=3, normalize=normalize, max_cycles=5)
    obs, _ = env.reset(seed=0)
    for _ in range(5):
        obs, reward, *_ = env.step(np.array(actions, np.float32))
        assert env.observation_space.contains(obs)
        assert np.isfinite(reward)


# --- AEC env, Gymnasium team env and vector env (issue 8, item 1) -----------------

BAD_DTYPE_ACTIONS = [
    None,
    "dash",
    ["a", "b", "c", "d"],
    np.array([object(), None, 1, 2], dtype=object),
]


@given(seed=st.integers(0, 2**32), n=st.integers(1, 3), data=st.data())
@settings(max_examples=25, deadline=None)
def test_aec_random_play_keeps_its_invariants(seed, n, data):
    env = sos_soccer_env.env(players_per_team=n, max_cycles=4)
    with pytest.raises(AssertionError, match="reset"):
        env.step(np.zeros(4, np.float32))
    env.reset(seed=seed)
    steps = 0
    for agent in env.agent_iter(max_iter=8 * n * 4):
        obs, reward, term, trunc, info = env.last()
        assert env.observation_space(agent).contains(obs)
        assert np.isfinite(reward) and not trunc
        if term:
            env.step(None)
            continue
        a = np.array(data.draw(st.lists(FLOATS, min_size=4, max_size=4)), np.float32)
        env.step(a)
        steps += 1
        assert set(env.agents) <= set(env.possible_agents)
    assert env.agents == [] and steps == 4 * 2 * n


def test_aec_invalid_action_is_rejected_at_once_and_the_env_stays_usable():
    env = sos_soccer_env.env(players_per_team=1, max_cycles=3)
    env.reset(seed=1)
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.nan, 0, 0, 0], np.float32))
    env.step(np.zeros(4, np.float32))
    env.step(np.zeros(4, np.float32))


def team_trajectory(opponent, bad=None, steps=4):
    env = sos_soccer_env.SoccerTeamEnv(players_per_team=2, opponent=opponent, max_cycles=6)
    env.reset(seed=3)
    if bad is not None:
        with pytest.raises(ValueError):
            env.step(bad)
    return [env.step(np.full((2, 4), 30.0, np.float32))[0] for _ in range(steps)]


@pytest.mark.parametrize("bad", [*BAD_DTYPE_ACTIONS, np.zeros((2, 3)), np.full((2, 4), np.nan)])
def test_team_env_rejects_bad_actions_without_a_trace(bad):
    env = sos_soccer_env.SoccerTeamEnv(players_per_team=2, max_cycles=3)
    with pytest.raises(ValueError, match="before reset"):
        env.step(np.zeros((2, 4), np.float32))
    # A deterministic opponent: the game after a rejected step equals one without it.
    want = team_trajectory("chase")
    got = team_trajectory("chase", bad)
    assert all(np.array_equal(a, b) for a, b in zip(want, got))


def test_team_env_rejected_step_does_not_advance_a_random_opponent():
    want = team_trajectory("random")
    got = team_trajectory("random", np.full((2, 4), np.nan, np.float32))
    assert all(np.array_equal(a, b) for a, b in zip(want, got))


def vector_trajectory(bad_calls, steps=5):
    # No match ends within these steps: on an autoreset step actions are not
    # used, and (as Gymnasium's NEXT_STEP mode has it) not checked either.
    env = sos_soccer_env.vector_env(2, players_per_team=2, max_cycles=10)
    with pytest.raises(ValueError, match="before reset"):
        env.step(np.zeros((2, 4, 4), np.float32))
    env.reset(seed=[5, 6])
    out = []
    for k in range(steps):
        for bad in bad_calls.get(k, []):
            with pytest.raises(ValueError):
                env.step(bad)
        obs, rew, term, trunc, infos = env.step(np.full((2, 4, 4), 20.0, np.float32))
        assert env.observation_space.contains(obs) and np.isfinite(rew).all()
        out.append((obs, rew, term))
    return out


@given(data=st.data())
@settings(max_examples=30, deadline=None)
def test_vector_env_rejected_steps_leave_no_trace(data):
    """NaN/inf anywhere, wrong shapes and non-numeric input: a ValueError, and
    the matches go on exactly as if the bad call had never been made."""
    bad_calls = {}
    for k in data.draw(st.lists(st.integers(0, 4), max_size=4)):
        kind = data.draw(st.sampled_from(["nonfinite", "shape", "dtype"]))
        if kind == "nonfinite":
            a = np.zeros((2, 4, 4), np.float32)
            idx = tuple(data.draw(st.integers(0, s - 1)) for s in a.shape)
            a[idx] = data.draw(BAD_VALUES)
        elif kind == "shape":
            a = np.zeros(data.draw(st.sampled_from([(2, 4), (1, 4, 4), (2, 4, 5), (3, 4, 4)])))
        else:
            a = data.draw(st.sampled_from(BAD_DTYPE_ACTIONS))
        bad_calls.setdefault(k, []).append(a)
    want = vector_trajectory({})
    got = vector_trajectory(bad_calls)
    for (o1, r1, t1), (o2, r2, t2) in zip(want, got):
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
        np.testing.assert_array_equal(t1, t2)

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

"""Every config inside the documented ranges plays whole games (issue 15, item 1).

Hypothesis draws every option of the table "Accepted ranges" of docs/configuration.md inside
its range (its ends, and uniform and log-uniform draws), the booleans and the
reward mode, builds ``sos_soccer_env.parallel_env(...)`` with them (the public
API only) and plays one whole game with random actions: uniform in the action
space and beyond it, extreme finite values, and a player that chases the ball.
Every observation must lie in the observation space, every reward must be
finite, and the final fitness too. Values just outside a range are a
ValueError naming the option.

``SOS_CAMPAIGN_CASES=N`` sets the number of games (CI: 40). Games are short
(at most 120 cycles) so that the many options get the time; the Rust property
test ``rust/core/tests/config_limits.rs`` plays games of every length.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sos_soccer_env

CASES = int(os.environ.get("SOS_CAMPAIGN_CASES", "40"))

#: docs/configuration.md's table: option -> (low, high, low excluded, integer).
RANGES: dict[str, tuple[float, float, bool, bool]] = {
    "players_per_team": (1, 30, False, True),
    "cycle_ms": (1, 60000, False, True),
    "start_jitter": (0, 1000, False, False),
    "max_distance": (0, 10000, True, False),
    "field.length": (1, 1000, False, False),
    "field.width": (1, 1000, False, False),
    "field.goal_half_width": (0, 500, True, False),
    "field.player_margin": (0, 1000, False, False),
    "physics.player_size": (0, 10, True, False),
    "physics.ball_size": (0, 10, True, False),
    "physics.player_decay": (0, 1, False, False),
    "physics.ball_decay": (0, 1, False, False),
    "physics.player_speed_max": (0, 100, True, False),
    "physics.player_accel_max": (0, 100, True, False),
    "physics.dash_power_rate": (0, 10, True, False),
    "physics.inertia_moment": (0, 1000, False, False),
    "physics.kick_power_rate": (0, 10, True, False),
    "physics.kickable_margin": (0, 10, True, False),
    "physics.ball_accel_max": (0, 100, True, False),
    "physics.ball_speed_max": (0, 100, True, False),
    "physics.max_power": (0, 1000, True, False),
    "physics.max_moment": (0, 180, True, False),
    "physics.player_rand": (0, 1, False, False),
    "physics.ball_rand": (0, 1, False, False),
    "fitness.coverage_weight": (0, 1e12, False, False),
    "fitness.near_ball_weight": (0, 1e12, False, False),
    "fitness.kick_weight": (0, 1e12, False, False),
    "fitness.ball_towards_goal_weight": (0, 1e12, False, False),
    "fitness.goal_weight": (1e-6, 1e12, False, False),
    "fitness.coverage_every": (1, 2**32 - 1, False, True),
    "fitness.near_ball_every": (1, 2**32 - 1, False, True),
    "fitness.ball_towards_goal_every": (1, 2**32 - 1, False, True),
    "fitness.coverage_grid": (1, 64, False, True),
    "fitness.kick_cap": (0, 2**32 - 1, False, True),
    "fitness.out_kick_value": (0, 1, False, False),
}
#: The smallest positive f32 (an open range starts just above 0).
TINY = 1.401298464324817e-45


def value_in(low: float, high: float, low_open: bool, integer: bool) -> st.SearchStrategy:
    if integer:
        log = st.floats(0, math.log(high)).map(lambda t: round(math.exp(t)))
        return st.one_of(
            st.sampled_from([int(low), int(high)]),
            st.integers(int(low), int(high)),
            log.map(lambda v: min(max(v, int(low)), int(high))),
        )
    lo = TINY if low_open else low
    log_lo = max(lo, 1e-30)
    return st.one_of(
        st.sampled_from([lo, high]),
        st.floats(lo, high),
        st.floats(math.log(log_lo), math.log(high)).map(
            lambda t: min(max(math.exp(t), lo), high)
        ),
    )


@st.composite
def configs(draw) -> dict:
    options: dict = {"field": {}, "physics": {}, "fitness": {}}
    for name, spec in RANGES.items():
        value = draw(value_in(*spec))
        if "." in name:
            section, key = name.split(".")
            options[section][key] = value
        else:
            options[name] = value
    # The mouth is at most half the width: draw it as a fraction of that.
    half = options["field"]["width"] / 2
    options["field"]["goal_half_width"] = max(
        TINY, options["field"]["goal_half_width"] / 500 * half
    )
    options["max_cycles"] = draw(st.one_of(st.integers(1, 40), st.integers(1, 120)))
    options["noise"] = draw(st.booleans())
    options["normalize"] = draw(st.booleans())
    options["reward_mode"] = draw(st.sampled_from(["fitness", "zero_sum", "goals"]))
    return options


EXTREMES = np.array([3.4e38, -3.4e38, 1e30, -1e30, 0.0, -0.0, 1e-40, 100.0, -180.0], np.float32)


def act(style: int, obs: np.ndarray, normalize: bool, rng: np.random.Generator) -> np.ndarray:
    if style == 0:  # uniform, half again beyond the bounds
        hi = np.array([1.5, 1.5, 1.5, 1.5] if normalize else [150, 270, 150, 270], np.float32)
        return rng.uniform(-hi, hi).astype(np.float32)
    if style == 1:  # extreme but finite
        return rng.choice(EXTREMES, 4)
    # chase the ball and kick it at the goal (observation 1: ball, 12: goal direction)
    scale = 180.0 if normalize else 1.0
    ball, goal = obs[1] * scale, obs[12] * scale
    if normalize:
        return np.array([1.0, ball / 180, 1.0, goal / 180], np.float32)
    return np.array([100.0, ball, 100.0, goal], np.float32)


@settings(
    max_examples=CASES,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(options=configs(), seed=st.integers(0, 2**64 - 1), actions_seed=st.integers(0, 2**32))
def test_every_accepted_config_plays_a_whole_game_finitely(options, seed, actions_seed):
    env = sos_soccer_env.parallel_env(**options)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(actions_seed)
    styles = {a: int(rng.integers(0, 3)) for a in env.possible_agents}
    normalize = options["normalize"]
    cycles = 0
    infos = {}
    while env.agents:
        for agent, o in obs.items():
            assert env.observation_space(agent).contains(o), (agent, o)
        actions = {a: act(styles[a], obs[a], normalize, rng) for a in env.agents}
        obs, rewards, terms, truncs, infos = env.step(actions)
        cycles += 1
        assert all(math.isfinite(r) for r in rewards.values()), rewards
    assert cycles == options["max_cycles"]
    for agent, o in obs.items():
        assert env.observation_space(agent).contains(o), (agent, o)
    final = env.result()
    assert all(math.isfinite(f) and f >= 0 for f in final["fitness"].values()), final
    assert np.isfinite(infos[env.possible_agents[0]]["fitness"]).all()


@pytest.mark.parametrize(
    "options, option",
    [
        ({"start_jitter": 3e38}, "start_jitter"),
        ({"physics": {"dash_power_rate": 3e38}, "noise": True}, "physics.dash_power_rate"),
        ({"fitness": {"goal_weight": 1e-38}}, "fitness.goal_weight"),
        ({"max_cycles": 100_001}, "max_cycles"),
        ({"field": {"length": 1001.0}}, "field.length"),
        ({"physics": {"max_moment": 181.0}}, "physics.max_moment"),
    ],
)
def test_configs_outside_the_ranges_are_a_value_error_naming_the_option(options, option):
    with pytest.raises(ValueError, match=rf"`{option}` = .*: expected"):
        sos_soccer_env.parallel_env(**options)

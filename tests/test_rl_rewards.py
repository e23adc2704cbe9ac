"""Reward presets, the opponent schedule and the critic's state view (issue 16).

The shaping is checked against a potential computed here from ``state()``
(a second implementation of ``rust/core/src/shaping.rs``'s formula); the
constructed ball-there-and-back cases are in ``rust/core/tests/match_rules.rs``.
"""

from __future__ import annotations

import numpy as np
import pytest

import sos_soccer_env
from sos_soccer_env.rl.opponents import PFSP_FLOOR, OpponentSchedule, pfsp_weight
from sos_soccer_env.rl.rewards import REWARD_PRESETS, reward_options
from sos_soccer_env.teams.policies import load_policy

LENGTH, HALF = 105.0, 52.5


def potential(state: np.ndarray, n: int, progress: float, approach: float) -> float:
    """Home's team potential from ``state()`` (x, y, vx, vy, dir per player, then the
    ball): ball progress and ball approach."""
    players = state[: 2 * n * 5].reshape(2 * n, 5)[:, :2].astype(np.float64)
    ball = state[2 * n * 5 : 2 * n * 5 + 2].astype(np.float64)
    to_home_goal = np.hypot(ball[0] + HALF, ball[1])
    to_away_goal = np.hypot(ball[0] - HALF, ball[1])
    near = [np.min(np.hypot(*(team - ball).T)) for team in (players[:n], players[n:])]
    return progress * (to_home_goal - to_away_goal) / LENGTH + approach * (
        near[1] - near[0]
    ) / LENGTH


def player_potentials(state: np.ndarray, n: int, weight: float) -> np.ndarray:
    """Each player's own potential: minus its distance to the ball over the length."""
    players = state[: 2 * n * 5].reshape(2 * n, 5)[:, :2].astype(np.float64)
    ball = state[2 * n * 5 : 2 * n * 5 + 2].astype(np.float64)
    return -weight * np.hypot(*(players - ball).T) / LENGTH


def test_presets_are_env_options_and_unknown_names_are_named():
    assert set(REWARD_PRESETS) == {"paper", "zero_sum", "progress", "scoring"}
    for name in REWARD_PRESETS:
        sos_soccer_env.parallel_env(**reward_options(name)).reset(seed=0)
    assert reward_options("progress")["shaping"]["gamma"] == 1.0
    assert reward_options("progress", gamma=0.9)["shaping"]["gamma"] == 0.9
    assert "shaping" not in reward_options("zero_sum", gamma=0.9)
    # The learner presets pay nothing for kicks as such.
    assert reward_options("zero_sum")["fitness"]["kick_weight"] == 0.0
    with pytest.raises(ValueError, match="unknown reward preset 'nope'; allowed: paper"):
        reward_options("nope")
    # A preset is a fresh copy: changing it changes no preset.
    reward_options("progress")["shaping"]["ball_progress"] = 99.0
    assert REWARD_PRESETS["progress"]["shaping"]["ball_progress"] == 1.0


@pytest.mark.parametrize("preset, gamma", [("progress", 1.0), ("progress", 0.9), ("scoring", 1.0)])
def test_progress_rewards_are_goals_plus_the_potential_difference(preset, gamma):
    """Every player's reward each cycle is its team's goal difference of the cycle
    plus gamma * phi(s') - phi(s) of the team potential (away's is minus home's)
    plus the same of its own potential. Two chase teams: the ball moves both ways."""
    n = 3
    options = reward_options(preset, gamma=gamma)
    options["shaping"]["ball_approach"] = 0.3  # all three terms at once
    env = sos_soccer_env.parallel_env(players_per_team=n, max_cycles=120, noise=True,
                                      **options)  # fmt: skip
    obs, _ = env.reset(seed=4)
    w = options["shaping"]
    home, away = load_policy("chase"), load_policy("chase")
    phi = potential(env.state(), n, w["ball_progress"], w["ball_approach"])
    own = player_potentials(env.state(), n, w["player_approach"])
    total_shaping = 0.0
    moved_forward = 0
    for cycle in range(120):
        before = env.state()
        acts = np.concatenate([
            home.act(np.stack([obs[f"home_{i}"] for i in range(n)])),
            away.act(np.stack([obs[f"away_{i}"] for i in range(n)])),
        ])  # fmt: skip
        obs, rewards, terms, _, _ = env.step(dict(zip(env.agents, acts)))
        after = env.state()
        goals = (after[-2] - before[-2]) - (after[-1] - before[-1])
        phi_next = potential(after, n, w["ball_progress"], w["ball_approach"])
        own_next = player_potentials(after, n, w["player_approach"])
        shaping = gamma * phi_next - phi
        personal = gamma * own_next - own
        for i, agent in enumerate(env.possible_agents):
            team = 1.0 if i < n else -1.0
            expect = team * (goals + shaping) + personal[i]
            assert rewards[agent] == pytest.approx(expect, abs=3e-6), (cycle, agent)
        ball_dx = after[2 * n * 5] - before[2 * n * 5]
        ball_dy = after[2 * n * 5 + 1] - before[2 * n * 5 + 1]
        if goals == 0 and abs(ball_dx) > 0.3 and abs(ball_dy) < 0.1 * abs(ball_dx):
            # A ball moving towards +x raises home's progress term, towards -x lowers it.
            progress = potential(after, n, 1.0, 0.0) - potential(before, n, 1.0, 0.0)
            assert np.sign(progress) == np.sign(ball_dx)
            moved_forward += 1
        total_shaping += shaping
        phi, own = phi_next, own_next
    assert moved_forward > 0
    if gamma == 1.0:  # the sum over the game is the end's potential minus the start's
        phi_end = phi
        env.reset(seed=4)
        phi0 = potential(env.state(), n, w["ball_progress"], w["ball_approach"])
        assert total_shaping == pytest.approx(phi_end - phi0, abs=1e-4)


@pytest.mark.parametrize("preset, parked", [("progress", 0.99), ("scoring", 0.198)])
def test_a_goal_is_worth_more_than_a_ball_parked_on_the_goal_line(preset, parked):
    """A game's shaping (discount 1) is phi(end) - phi(start) (tested above), so by hand,
    from the centre spot: a ball left at rest 0.5 m before the opponent goal line earns
    w (104.5 - 0.5) / 105 = 0.99 w; a goal nets +1 (the ball is back on the centre spot
    at the end). With ``progress`` (w = 1) the two are worth the same; with ``scoring``
    (w = 0.2) a goal is worth 5 parked balls."""
    w = reward_options(preset)["shaping"]["ball_progress"]
    n = 1
    state = np.zeros(2 * n * 5 + 4, np.float32)
    state[0], state[5] = -10.0, 10.0  # the players: only the ball terms matter here
    start = potential(state, n, w, 0.0)
    state[2 * n * 5] = 52.0
    earned = potential(state, n, w, 0.0) - start
    assert earned == pytest.approx(parked, abs=1e-3)
    goal = 1.0
    assert (goal / earned > 5.0) == (preset == "scoring")


def test_shaping_does_not_touch_the_fitness():
    plain = sos_soccer_env.parallel_env(max_cycles=60)
    shaped = sos_soccer_env.parallel_env(max_cycles=60, **reward_options("progress"))
    for env in (plain, shaped):
        env.reset(seed=2)
        for _ in range(60):
            env.step({a: np.array([80.0, 5.0, 100.0, 0.0], np.float32) for a in env.agents})
    assert plain.result()["fitness"] == shaped.result()["fitness"]


def test_bad_shaping_options_are_named():
    with pytest.raises(ValueError, match="shaping.gamma"):
        sos_soccer_env.parallel_env(shaping={"gamma": 1.5})
    with pytest.raises(ValueError, match="unknown shaping setting"):
        sos_soccer_env.parallel_env(shaping={"ball_progres": 1.0})


# -- the opponent schedule --------------------------------------------------------------


def test_schedule_walks_the_ladder_then_draws_by_pfsp():
    s = OpponentSchedule([("still", "S"), ("chase", "C")], promote_at=0.75, window=4)
    rng = np.random.default_rng(0)
    assert s.stage_name() == "still" and s.sample(rng) == "S"
    still = s.draw(rng)
    for goals_for, goals_against in ((1, 0), (1, 0), (0, 1)):
        s.record(still, goals_for, goals_against)
    assert s.stage_name() == "still"  # 3 games: the window is not full
    s.record(still, 2, 1)  # 3 wins of 4 = 0.75: passed
    assert s.stage_name() == "chase"
    # Its record by both rules (games recorded without their fitness count in goals only).
    assert s.promotions == [{"passed": "still", "games": 4, "steps": 0,
                             "by_goals": {"won": 3, "drawn": 0, "lost": 1},
                             "by_fitness": {"won": 0, "drawn": 0, "lost": 0}}]  # fmt: skip
    chase = s.draw(rng)
    for _ in range(3):
        s.record(chase, 1, 0)
    s.record(chase, 0, 0)  # a draw is half: 3.5 / 4 >= 0.75
    assert s.in_pool_stage and s.stage_name() == "pfsp"
    s.add_snapshot("self@1", "P")
    # PFSP: the never-met snapshot (p = 0.5) is drawn far more often than beaten bots.
    draws = [s.draw(rng).name for _ in range(4000)]
    p_still = (3 + 0.5) / (4 + 1)  # 3 points in 4 games, one prior game at 0.5
    assert still.win_rate() == pytest.approx(p_still)
    weights = {o.name: pfsp_weight(o.win_rate()) for o in s.pool()}
    total = sum(weights.values())
    for name, w in weights.items():
        assert draws.count(name) / len(draws) == pytest.approx(w / total, abs=0.03)
    assert pfsp_weight(1.0) == PFSP_FLOOR and pfsp_weight(0.0) == 1.0 + PFSP_FLOOR


def test_schedule_without_self_play_stays_on_the_last_rung():
    s = OpponentSchedule([("chase", "C")], window=2, self_play=False)
    chase = s.draw(np.random.default_rng(0))
    for _ in range(10):
        s.record(chase, 3, 0)
    assert s.stage_name() == "chase" and not s.promotions


def test_schedule_keeps_the_last_snapshots_and_rejects_bad_settings():
    s = OpponentSchedule([], self_play=True, max_snapshots=2)
    with pytest.raises(ValueError, match="pool is empty"):
        s.draw(np.random.default_rng(0))
    for i in range(5):
        s.add_snapshot(f"self@{i}", i)
    assert [o.name for o in s.pool()] == ["self@3", "self@4"]
    with pytest.raises(ValueError, match="promote_at"):
        OpponentSchedule([("a", 1)], promote_at=0.0)
    with pytest.raises(ValueError, match="empty"):
        OpponentSchedule([], self_play=False)


# -- the centralized critic's view ------------------------------------------------------


def test_states_look_the_same_from_both_sides_of_a_mirrored_start():
    """Without jitter the start formation is mirrored, so the learner's view of the
    state (own players first, attacking +x) is the same for home and away."""
    pytest.importorskip("stable_baselines3")
    from sos_soccer_env.rl.sb3 import SharedTeamVecEnv

    views = []
    for side in ("home", "away"):
        env = SharedTeamVecEnv(1, opponent="still", learner_side=side, seed=0, start_jitter=0.0)
        env.reset()
        views.append(env.states()[0])
    assert views[0].shape == (env.state_size,) == (11 * 2 * 6 + 5,)
    np.testing.assert_allclose(views[0], views[1], atol=1e-5)
    # Own players are first and attack +x: home's own x are all <= 0 at the start.
    own_x = views[0][: 11 * 6 : 6]
    assert np.all(own_x <= 1e-6) and views[0][-1] == 0.0


def test_a_schedule_that_promotes_by_fitness_counts_the_paper_s_rule():
    """Goalless games won on fitness (the ball-towards-goal samples): no promotion when
    goals decide, promotion when fitness does (the evaluation's and the league's rule)."""
    by_goals = OpponentSchedule([("still", "S"), ("chase", "C")], promote_at=0.8, window=3)
    by_fitness = OpponentSchedule(
        [("still", "S"), ("chase", "C")], promote_at=0.8, window=3, promote_by="fitness"
    )
    for s in (by_goals, by_fitness):
        for _ in range(3):
            s.record(s.ladder[0], 0, 0, fitness=(250_000.0, 1_000.0))
    assert by_goals.stage_name() == "still"  # three draws: 0.5 a game
    assert by_fitness.stage_name() == "chase"  # three wins
    # A 1-0 win on goals with the lower fitness is a loss by the paper's rule.
    by_fitness.record(by_fitness.ladder[1], 1, 0, fitness=(1.0, 2.0))
    assert by_fitness.ladder[1].points == 0.0
    with pytest.raises(ValueError, match="needs each game's fitness"):
        by_fitness.record(by_fitness.ladder[1], 1, 0)
    with pytest.raises(ValueError, match="promote_by must be one of"):
        OpponentSchedule([("a", 1)], promote_by="score")

"""Scripted variants of the chase bot against chase: how much a small change wins.

    python docs/chase_variants.py

20 seeds from 5000, both sides, noise on, 1 m start jitter (the league's options);
prints each team's win rate by fitness (the paper's rule) and by goals, and the goals
for and against per game. docs/rl-baselines.md, section 5, quotes it.
"""

from __future__ import annotations

from sos_soccer_env.study.league import play_games
from sos_soccer_env.teams.policies import load_policy

CHASE = load_policy("chase")
# Observation columns (SPEC 2): 0 ball distance, 10 own goal distance, 11 opponent goal.
BALL, OWN_GOAL, OPPONENT_GOAL = 0, 10, 11


class Variant:
    """Chase's actions, then ``change(observations, actions)`` edits them in place."""

    stateless = True

    def __init__(self, change):
        self.change = change

    def reset(self, seed=None):
        pass

    def act(self, o):
        a = CHASE.act(o).copy()
        self.change(o, a)
        return a


def stay_home(own: float, ball: float):
    def change(o, a):
        a[(o[:, OWN_GOAL] < own) & (o[:, BALL] > ball), 0] = 0.0

    return change


def stand_when_far(ball: float):
    def change(o, a):
        a[o[:, BALL] > ball, 0] = 0.0

    return change


def soft_kick(goal: float, power: float):
    def change(o, a):
        a[o[:, OPPONENT_GOAL] > goal, 2] = power

    return change


def against_chase(team, seeds: int = 20) -> tuple[float, float, float, float]:
    games = [(team, CHASE, 5000 + s) for s in range(seeds)]
    games += [(CHASE, team, 5000 + s) for s in range(seeds)]
    results = play_games(games, max_cycles=300, noise=True, start_jitter=1.0)
    by_fitness = by_goals = goals_for = goals_against = 0
    for k, r in enumerate(results):
        me, them = (0, 1) if k < seeds else (1, 0)
        by_fitness += r["fitness"][me] > r["fitness"][them]
        by_goals += r["score"][me] > r["score"][them]
        goals_for += r["score"][me]
        goals_against += r["score"][them]
    n = len(results)
    return by_fitness / n, by_goals / n, goals_for / n, goals_against / n


if __name__ == "__main__":
    teams = {
        "chase": CHASE,
        "stay home (own goal < 20 m, ball > 15 m)": Variant(stay_home(20, 15)),
        "stay home (own goal < 25 m, ball > 20 m)": Variant(stay_home(25, 20)),
        "stay home (own goal < 15 m, ball > 10 m)": Variant(stay_home(15, 10)),
        "stand when the ball is over 40 m away": Variant(stand_when_far(40)),
        "stand when the ball is over 30 m away": Variant(stand_when_far(30)),
        "kick at 30 over 40 m from goal": Variant(soft_kick(40, 30)),
        "kick at 50 over 30 m from goal": Variant(soft_kick(30, 50)),
    }
    print("team: won by fitness, won by goals, goals for, goals against (per game)")
    for name, team in teams.items():
        print(f"{name}: " + ", ".join(f"{x:.3f}" for x in against_chase(team)))

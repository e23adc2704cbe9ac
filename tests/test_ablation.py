"""benchmarks/ablation.py: its held-out check agrees with sos-league's head-to-head table
(a second implementation of the same games), and its bar is issue 36's."""

import importlib.util
from pathlib import Path

from sos_soccer_env.study.league import run_league

ROOT = Path(__file__).resolve().parents[1]
CHAMPION = ROOT / "docs" / "champions" / "islands-s1.json"


def ablation():
    spec = importlib.util.spec_from_file_location("ablation", ROOT / "benchmarks" / "ablation.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_held_out_check_is_the_leagues_head_to_head():
    module = ablation()
    seeds = 2
    mine = module.evaluate(CHAMPION, seeds)
    league = run_league(
        [("champion", f"evolved:{CHAMPION}")] + [(bot, bot) for bot in module.BOTS],
        seeds=seeds, first_seed=module.FIRST_EVAL_SEED, bootstrap=10,
    )  # fmt: skip
    games = [g for g in league["games"] if "champion" in (g["home"], g["away"])]
    for bot in module.BOTS:
        row = mine[bot]
        against = [g for g in games if bot in (g["home"], g["away"])]
        assert row["games"] == len(against) == 2 * seeds
        side = [0 if g["home"] == "champion" else 1 for g in against]
        wins = sum(g["fitness"][s] > g["fitness"][1 - s] for g, s in zip(against, side))
        goals = sum(g["score"][s] for g, s in zip(against, side))
        conceded = sum(g["score"][1 - s] for g, s in zip(against, side))
        assert (row["wins"], row["goals_for"], row["goals_against"]) == (wins, goals, conceded)
        (h2h,) = [
            h for h in league["head_to_head"] if {h["team"], h["opponent"]} == {"champion", bot}
        ]
        by_goals = h2h["by_goals"] if h2h["team"] == "champion" else h2h["by_goals"][::-1]
        assert row["by_goals"] == by_goals


def test_the_bar_is_60_percent_against_chase_and_a_goal_a_game_against_still():
    passes = ablation().passes

    def check(chase_wins, still_goals):
        return passes({"chase": {"wins": chase_wins, "games": 40},
                       "still": {"goals_for": still_goals, "games": 40}})  # fmt: skip

    assert check(24, 40) and not check(23, 40) and not check(40, 39)

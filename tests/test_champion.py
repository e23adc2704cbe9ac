"""The committed champions meet issue 13's and issue 36's bar, measured the way a user
measures it: 20 seeds no run has seen, both sides, noise on, 1 m start jitter; each beats
chase in at least 60% of 40 games and scores at least one goal a game against still.
``restarts-s1.json`` is what the README's main command makes (``--preset restarts``),
``islands-s1.json`` the islands preset's seed 1;
``default.json`` the chase preset's seed 3, the studies' reference team; ``strong.json``
(``--preset strong --seed 8004``) also beats positional. The commands
that made them are in docs/champions/README.md."""

import json
from pathlib import Path

import pytest

from sos_soccer_env.envs.parallel import play_game
from sos_soccer_env.teams.bots import ChaseBot, StillBot, make_bot
from sos_soccer_env.teams.policies import EvolvedTeam

CHAMPIONS = Path(__file__).resolve().parents[1] / "docs" / "champions"
CHAMPION = CHAMPIONS / "default.json"
SEEDS = range(60_000, 60_020)
OPTIONS = {"noise": True, "start_jitter": 1.0}


def record(team, opponent) -> tuple[int, int, int, int]:
    """Wins, games, goals for and against of ``team`` over SEEDS, home and away."""
    wins = games = goals_for = goals_against = 0
    for seed in SEEDS:
        for home in (True, False):
            h, a = (team, opponent) if home else (opponent, team)
            r = play_game(h, a, seed, **OPTIONS)
            me, them = ("home", "away") if home else ("away", "home")
            wins += r["fitness"][me] > r["fitness"][them]
            games += 1
            goals_for += r["score"][me]
            goals_against += r["score"][them]
    return wins, games, goals_for, goals_against


@pytest.mark.parametrize(
    "name",
    ["default.json", "islands-s1.json", "restarts-s1.json", "worst-s1000.json", "strong.json"],
)
def test_the_committed_champion_beats_chase_and_scores_against_still(name):
    champion = EvolvedTeam.load(CHAMPIONS / name)
    wins, games, goals_for, goals_against = record(champion, ChaseBot())
    assert games == 40
    assert wins >= 24, (wins, goals_for, goals_against)
    wins, games, goals_for, _ = record(champion, StillBot())
    assert goals_for >= games, (wins, goals_for)


def test_the_strong_champion_beats_positional_on_goals_too():
    # Issue 36 item 2's bar on seeds its league did not use: at least half of
    # 40 games by the paper's rule, and as many goals scored as conceded.
    champion = EvolvedTeam.load(CHAMPIONS / "strong.json")
    wins, games, goals_for, goals_against = record(champion, make_bot("positional"))
    assert games == 40
    assert wins >= 20 and goals_for >= goals_against, (wins, goals_for, goals_against)


def test_the_same_games_are_lost_by_an_unevolved_team(tmp_path):
    # The bar is not trivial: a team with the champion's biases and no
    # connections (where the run started from) loses these games to chase.
    genome = json.loads(CHAMPION.read_text())
    genome["weights"] = [[0.0] * len(row) for row in genome["weights"]]
    unevolved = tmp_path / "unevolved.json"
    unevolved.write_text(json.dumps(genome))
    wins, _, _, _ = record(EvolvedTeam.load(unevolved), ChaseBot())
    assert wins <= 4

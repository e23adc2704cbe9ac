"""The league: batched games equal play_game, ratings, outputs, and chase above still."""

import json

import numpy as np
import pytest

from sos_soccer_env import cli
from sos_soccer_env.envs.parallel import play_game
from sos_soccer_env.study import league
from sos_soccer_env.teams.policies import EvolvedTeam, load_policy


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("evo")
    args = ["train", "--population", "6", "--generations", "4", "--seed", "2"]
    assert cli.main(args + ["--hall-of-fame-interval", "2", "--out", str(out), "-q"]) == 0
    return out


def test_batched_games_are_the_games_play_game_plays(run_dir):
    champion = EvolvedTeam.load(run_dir / "champion.json")
    first = EvolvedTeam.load(run_dir / "hall_of_fame" / "gen-000000.json")
    rnd, chase = load_policy("random", seed=1), load_policy("chase")
    options = {"noise": True, "start_jitter": 1.0, "max_cycles": 120}
    games = [(champion, first, 0), (chase, champion, 1), (rnd, first, 2), (champion, rnd, 3),
             (champion, champion, 4)]  # fmt: skip
    batched = league.play_games(games, batch_size=3, **options)
    for (home, away, seed), got in zip(games, batched):
        want = play_game(home, away, seed=seed, **options)
        assert got["score"] == [want["score"]["home"], want["score"]["away"]]
        assert got["fitness"] == [want["fitness"]["home"], want["fitness"]["away"]]
        assert got["cycles"] == 120


def test_seeds_matter_with_noise_and_jitter():
    chase, still = load_policy("chase"), load_policy("still")
    results = league.play_games([(chase, still, s) for s in range(4)], max_cycles=150,
                                **league.LEAGUE_OPTIONS)  # fmt: skip
    assert len({tuple(r["fitness"]) for r in results}) > 1


def test_bradley_terry_recovers_the_order_and_is_finite_for_unbeaten_teams():
    # 0 beats 1 beats 2, 0 always beats 2.
    wins = np.array([[0, 7, 10], [3, 0, 8], [0, 2, 0]], float)
    logp = league.bradley_terry(wins)
    assert logp[0] > logp[1] > logp[2]
    assert abs(logp.mean()) < 1e-9 and np.all(np.isfinite(logp))
    # Equal records, equal strengths.
    assert np.allclose(league.bradley_terry(np.array([[0, 5.0], [5.0, 0]])), 0)


def test_parse_participant_names():
    assert league.parse_participant("chase") == ("chase", "chase")
    assert league.parse_participant("me=evolved:a/b/champion.json") == (
        "me", "evolved:a/b/champion.json",
    )  # fmt: skip
    assert league.parse_participant("evolved:runs/evo/champion.json")[0] == "evolved:evo/champion"
    with pytest.raises(ValueError, match="empty name"):
        league.parse_participant("=chase")


def test_league_ranks_chase_above_still_and_writes_table_json_and_png(run_dir, tmp_path):
    evolved = f"evo=evolved:{run_dir / 'champion.json'}"
    code = league.main(
        ["chase", "still", "random", evolved, "--seeds", "3", "--max-cycles", "150",
         "--bootstrap", "100", "--out", str(tmp_path)]
    )  # fmt: skip
    assert code == 0
    data = json.loads((tmp_path / "league.json").read_text())
    table = {row["name"]: row for row in data["table"]}
    assert data["games_played"] == 6 * 2 * 3  # 6 pairings, both sides, 3 seeds
    assert all(row["games"] == 18 for row in table.values())
    assert table["chase"]["rating"] > table["still"]["rating"]
    assert table["chase"]["won"] > table["still"]["won"]
    assert table["chase"]["goals_for"] > table["still"]["goals_for"]
    for row in table.values():
        assert row["won"] + row["drawn"] + row["lost"] == row["games"]
        assert row["rating_low"] <= row["rating"] + 1e-9 <= row["rating_high"] + 2e-9
    assert sum(r["goals_for"] for r in table.values()) == sum(
        r["goals_against"] for r in table.values()
    )
    assert data["seeds"] == [0, 1, 2] and data["options"]["noise"] is True
    md = (tmp_path / "league.md").read_text()
    assert md.startswith("| # | team |") and "chase" in md and "rating (95% CI)" in md
    assert (tmp_path / "league.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_league_by_goals_and_bad_input(tmp_path, capsys):
    data = league.run_league([("chase", "chase"), ("still", "still")], seeds=2, bootstrap=20,
                             win_by="goals", max_cycles=200)  # fmt: skip
    assert data["table"][0]["name"] == "chase" and data["win_by"] == "goals"
    with pytest.raises(ValueError, match="unique"):
        league.run_league([("a", "chase"), ("a", "still")])
    with pytest.raises(ValueError, match="at least 2"):
        league.run_league([("a", "chase")])
    assert league.main(["chase", "dribble", "--out", str(tmp_path)]) == 2
    assert "dribble" in capsys.readouterr().err


def test_league_with_a_ppo_participant(tmp_path):
    """A PPO model (the rl extra) takes part like any other spec."""
    import os

    try:
        import stable_baselines3  # noqa: F401
    except ImportError as err:
        if os.environ.get("CI"):
            raise  # CI installs the extra: fail, never skip
        pytest.skip(f"stable-baselines3 is not installed (the 'rl' extra): {err}")
    from sos_soccer_env.rl import baselines

    out = tmp_path / "ppo"
    assert baselines.main(
        ["ppo", "--opponent", "still", "--timesteps", "300", "--out", str(out),
         "--num-matches", "1", "--n-steps", "16", "--batch-size", "88", "--n-epochs", "1",
         "--max-cycles", "20", "--no-progress"]
    ) == 0  # fmt: skip
    data = league.run_league(
        [("ppo", f"ppo:{out / 'model.zip'}"), ("chase", "chase")], seeds=1, bootstrap=10,
        max_cycles=50,
    )  # fmt: skip
    assert {row["name"] for row in data["table"]} == {"ppo", "chase"}
    assert data["games_played"] == 2


def test_league_without_matplotlib_writes_the_table_and_says_how_to_get_the_png(
    tmp_path, capsys, monkeypatch
):
    # A plain install has no matplotlib: hide it (and its submodules) from import.
    import sys

    for name in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    code = league.main(
        ["chase", "still", "--seeds", "1", "--max-cycles", "20", "--bootstrap", "10",
         "--out", str(tmp_path)]
    )  # fmt: skip
    out = capsys.readouterr()
    assert code == 0, out.err
    assert (tmp_path / "league.md").read_text().startswith("| # | team |")
    assert json.loads((tmp_path / "league.json").read_text())["games_played"] == 2
    assert not (tmp_path / "league.png").exists()
    assert "| # | team |" in out.out and "Traceback" not in out.err
    last = out.out.strip().splitlines()[-1]
    assert "league.png" in last and "pip install '.[plots]' in the sos-soccer checkout" in last


def test_alpha_rank_shares_a_cycle_equally_and_ignores_what_it_beats():
    rock_paper_scissors = np.array([[0.5, 1.0, 0.0], [0.0, 0.5, 1.0], [1.0, 0.0, 0.5]])
    for alpha in (0.01, 1.0, 100.0, 1e4):
        np.testing.assert_allclose(league.alpha_rank(rock_paper_scissors, alpha), [1 / 3] * 3)
    # A fourth team that all three beat gets nothing; the cycle keeps a third each.
    with_loser = np.full((4, 4), 1.0)
    with_loser[:3, :3] = rock_paper_scissors
    with_loser[3, :] = 0.0
    with_loser[3, 3] = 0.5
    np.testing.assert_allclose(league.alpha_rank(with_loser), [1 / 3] * 3 + [0.0], atol=1e-12)
    # Transitive: all mass on the team nobody beats.
    transitive = np.array([[0.5, 0.6, 0.9], [0.4, 0.5, 0.7], [0.1, 0.3, 0.5]])
    np.testing.assert_allclose(league.alpha_rank(transitive), [1, 0, 0], atol=1e-9)


def test_alpha_rank_of_two_teams_is_the_ratio_of_fixation_probabilities():
    # Two teams, 1 scores 0.75 against 2: gain g = 0.75 - 0.25 for 1 over 2. The chain's
    # stationary odds are fix(1 invades 2) / fix(2 invades 1), with
    # fix(g) = (1 - e^(-alpha g)) / (1 - e^(-m alpha g)); by hand for alpha 0.01, m 50:
    # fix(0.5) = 0.0049875 / 0.2211992, fix(-0.5) = -0.0050125 / -0.2840254.
    import math

    def fix(g, alpha=0.01, m=league.ALPHA_RANK_POPULATION):
        return (1 - math.exp(-alpha * g)) / (1 - math.exp(-m * alpha * g))

    first = fix(0.5) / (fix(0.5) + fix(-0.5))
    assert abs(first - 0.56095) < 1e-4
    mass = league.alpha_rank(np.array([[0.5, 0.75], [0.25, 0.5]]), alpha=0.01)
    np.testing.assert_allclose(mass, [first, 1 - first], rtol=1e-9)
    with pytest.raises(ValueError, match="alpha"):
        league.alpha_rank(np.eye(2), alpha=0.0)
    with pytest.raises(ValueError, match="square"):
        league.alpha_rank(np.ones((2, 3)))


def test_league_with_alpha_rank_writes_the_payoff_matrix_and_masses(tmp_path, capsys):
    code = league.main(["chase", "still", "random", "--seeds", "2", "--max-cycles", "150",
                        "--bootstrap", "10", "--alpha-rank", "--no-plot",
                        "--out", str(tmp_path)])  # fmt: skip
    assert code == 0
    data = json.loads((tmp_path / "league.json").read_text())
    share = np.array(data["payoff"]["points_share"])
    np.testing.assert_allclose(share + share.T, 1.0, atol=1e-3)  # zero-sum, 0.5 diagonal
    masses = {row["name"]: row["alpha_rank"] for row in data["table"]}
    assert abs(sum(masses.values()) - 1.0) < 1e-9
    assert masses["chase"] > 0.99  # chase beats both bots
    md = (tmp_path / "league.md").read_text()
    assert "alpha-rank |" in md and "Points share of the row against the column" in md
    assert league.main(["chase", "still", "--alpha-rank", "--alpha", "-1", "--force",
                        "--out", str(tmp_path)]) == 2  # fmt: skip
    assert "alpha must be > 0, got -1" in capsys.readouterr().err


def test_a_league_is_not_written_over_without_force(tmp_path, capsys):
    """sos-league replaced an earlier league in --out (default runs/league) silently."""
    tiny = ["chase", "still", "--seeds", "1", "--max-cycles", "20", "--bootstrap", "10",
            "--no-plot", "--out", str(tmp_path)]  # fmt: skip
    assert league.main(tiny) == 0
    first = (tmp_path / "league.json").read_text()
    capsys.readouterr()
    assert league.main(["random", *tiny]) == 2
    err = capsys.readouterr().err
    assert err == (f"sos-league: {tmp_path} holds a league already: give another --out, "
                   "or --force to replace it\n")
    assert (tmp_path / "league.json").read_text() == first
    assert league.main(["random", *tiny, "--force"]) == 0
    assert "random" in (tmp_path / "league.json").read_text()


def test_every_record_gives_wins_draws_and_losses_by_goals_beside_the_paper_s_rule():
    """Issue 36 item 5: the table's other-rule column and the head-to-head table, counted
    again here from the league's own list of games."""
    out = league.run_league(
        [("still", "still"), ("chase", "chase"), ("random", "random")], seeds=3,
        first_seed=500, bootstrap=10,
    )  # fmt: skip

    def count(team, opponent, key):
        wdl = [0, 0, 0]
        for g in out["games"]:
            if {g["home"], g["away"]} != {team, opponent}:
                continue
            me = 0 if g["home"] == team else 1
            mine, theirs = g[key][me], g[key][1 - me]
            wdl[0 if mine > theirs else 2 if mine < theirs else 1] += 1
        return wdl

    for h2h in out["head_to_head"]:
        team, opponent = h2h["team"], h2h["opponent"]
        assert h2h["games"] == 6
        assert h2h["by_fitness"] == count(team, opponent, "fitness")
        assert h2h["by_goals"] == count(team, opponent, "score")
    for row in out["table"]:
        others = [n for n in ("still", "chase", "random") if n != row["name"]]
        by_goals = np.sum([count(row["name"], o, "score") for o in others], axis=0)
        assert row["by_goals"] == by_goals.tolist()
        assert row["by_fitness"] == [row["won"], row["drawn"], row["lost"]]
    # Still never scores: by goals it can only draw or lose.
    still = next(r for r in out["table"] if r["name"] == "still")
    assert still["by_goals"][0] == 0
    text = league.markdown(out)
    assert "W-D-L by goals" in text and "| by fitness | by goals |" in text

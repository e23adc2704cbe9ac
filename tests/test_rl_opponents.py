"""Opponents that teach (issue 37, item 2): the stronger bots, evolved champions and the
run's own snapshots as training opponents, and W/D/L by goals beside the paper's rule
(the higher fitness wins) in the schedule's records, its promotions and the evaluations."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sos_soccer_env.rl.opponents import OpponentSchedule

CHAMPION = Path(__file__).resolve().parents[1] / "docs" / "champions" / "default.json"


def test_the_schedule_keeps_wdl_by_goals_and_by_fitness_and_reports_them_at_promotion():
    s = OpponentSchedule([("still", "S"), ("chase", "C")], promote_at=0.75, window=2)
    s.record(s.draw(np.random.default_rng(0)), 1, 0, steps=10, fitness=(1.0, 2.0))  # W, L
    assert s.stage == 0
    s.record(s.ladder[0], 0, 0, steps=20, fitness=(3.0, 3.0))  # D, D: 1.5 of 2 by goals
    assert s.stage == 1
    by_goals = {"won": 1, "drawn": 1, "lost": 0}
    by_fitness = {"won": 0, "drawn": 1, "lost": 1}
    assert s.promotions == [{"passed": "still", "games": 2, "steps": 20,
                             "by_goals": by_goals, "by_fitness": by_fitness}]  # fmt: skip
    s.record(s.ladder[1], 0, 2, fitness=(5.0, 1.0))  # lost on goals, won by fitness
    state = s.state()
    assert state["promote_by"] == "goals"
    assert state["opponents"]["still"]["by_goals"] == by_goals
    assert state["opponents"]["still"]["by_fitness"] == by_fitness
    assert state["opponents"]["chase"]["by_goals"] == {"won": 0, "drawn": 0, "lost": 1}
    assert state["opponents"]["chase"]["by_fitness"] == {"won": 1, "drawn": 0, "lost": 0}


def test_a_resumed_schedule_keeps_its_wdl_and_an_older_state_starts_them_at_zero(tmp_path):
    from sos_soccer_env.rl import resume

    s = OpponentSchedule([("still", "S")], window=5)
    s.record(s.ladder[0], 2, 1, fitness=(1.0, 4.0))
    saved = json.loads(json.dumps(resume.schedule_state(s)))
    again = OpponentSchedule([("still", "S")], window=5)
    resume.restore_schedule(again, saved, tmp_path, None, ".zip")
    assert again.ladder[0].results() == s.ladder[0].results()
    for key in ("by_goals", "by_fitness"):
        del saved["record"]["still"][key]
    older = OpponentSchedule([("still", "S")], window=5)
    resume.restore_schedule(older, saved, tmp_path, None, ".zip")
    assert older.ladder[0].games == 1 and older.ladder[0].by_goals == [0, 0, 0]


def test_the_evaluation_counts_wdl_by_goals_and_by_fitness():
    from sos_soccer_env.rl.evaluation import against_opponents
    from sos_soccer_env.study.league import play_games
    from sos_soccer_env.teams.policies import load_policy

    chase, still = load_policy("chase"), load_policy("still")
    record = against_opponents(chase, [("still", still)], [5, 6], 300)["still"]
    # The same games by hand: both seeds from both sides.
    games = play_games([(chase, still, 5), (chase, still, 6), (still, chase, 5),
                        (still, chase, 6)], noise=True, start_jitter=1.0)  # fmt: skip
    mine = [(g["score"][k], g["score"][1 - k], g["fitness"][k], g["fitness"][1 - k])
            for g, k in zip(games, (0, 0, 1, 1))]  # fmt: skip

    def wdl(pairs):
        return {"won": sum(a > b for a, b in pairs), "drawn": sum(a == b for a, b in pairs),
                "lost": sum(a < b for a, b in pairs)}  # fmt: skip

    assert record["by_goals"] == wdl([(a, b) for a, b, _, _ in mine])
    assert record["by_fitness"] == wdl([(c, d) for _, _, c, d in mine])
    assert record["by_fitness"]["won"] == 4  # chase beats still on the paper's rule
    assert record["by_goals"]["won"] == round(record["win_rate"] * 4)


def test_positional_passing_an_evolved_champion_and_snapshots_are_training_opponents(tmp_path):
    pytest.importorskip("stable_baselines3")
    from sos_soccer_env.rl import baselines
    from sos_soccer_env.teams.policies import EvolvedTeam

    ladder = f"champion=evolved:{CHAMPION},positional,passing"
    args = baselines.build_parser().parse_args(["train", "--opponents", ladder])
    schedule = baselines.build_schedule(args)
    assert [o.name for o in schedule.ladder] == ["champion", "positional", "passing"]
    assert isinstance(schedule.ladder[0].policy, EvolvedTeam)
    # After the ladder every game draws from the rungs and the run's own snapshots.
    schedule.add_snapshot("self@0", schedule.ladder[1].policy)
    schedule.stage = len(schedule.ladder)
    rng = np.random.default_rng(0)
    drawn = {schedule.draw(rng).name for _ in range(200)}
    assert drawn == {"champion", "positional", "passing", "self@0"}

    code = baselines.main(
        ["train", "--algo", "ippo", "--opponents", ladder, "--timesteps", "880",
         "--seed", "2", "--out", str(tmp_path), "--num-matches", "2", "--n-steps", "20",
         "--batch-size", "220", "--n-epochs", "1", "--max-cycles", "10",
         "--eval-every", "100000", "--eval-seeds", "1", "--eval-opponents", "passing",
         "--snapshot-every", "400", "--no-progress"]
    )  # fmt: skip
    assert code == 0
    run = json.loads((tmp_path / "run.json").read_text())
    met = run["schedule"]["opponents"]
    champion = met["champion"]
    assert champion["games"] >= 8  # 2 matches x 4 games of 10 cycles: still its rung
    assert sum(champion["by_goals"].values()) == champion["games"]
    assert sum(champion["by_fitness"].values()) == champion["games"]
    assert any(name.startswith("self@") for name in met)
    last = run["last_eval"][0]
    assert sum(last["by_goals"].values()) == sum(last["by_fitness"].values()) == 2

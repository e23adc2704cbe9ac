"""sos-study (docs/evolved-vs-rl.md): the study's config, its measurements against hand
computations, and its quick mode end to end (the code path of the full study, at the
size of a CI check), including a second sitting that trains nothing again."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sos_soccer_env.study import evolved_vs_rl as study

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "docs" / "evolved-vs-rl" / "study.toml"
ARMS = {"ga-paper", "ga-chase", "ippo", "ippo-fitness", "mappo", "mappo-fitness", "ippo-self",
        "mappo-self"}  # fmt: skip
QUICK_ARMS = {"ga-paper", "ga-chase", "ippo", "mappo"}
# The second study: the RL baselines' defaults since 2026-12-17 (scoring, MAPPO sampling).
CURRENT_CONFIG = ROOT / "docs" / "evolved-vs-rl" / "current-baselines.toml"
CURRENT_ARMS = {"ga-paper", "ga-chase", "ippo", "mappo", "ippo-self", "mappo-self"}
# The second study again at 30 minutes a run (the longest budget).
THIRTY_CONFIG = ROOT / "docs" / "evolved-vs-rl" / "thirty-minutes.toml"


def evaluation(steps, seconds, chase):
    return {
        "player_steps": steps,
        "train_s": seconds,
        "records": [{"opponent": "chase", "fitness_win_rate": chase}],
    }


def test_the_value_at_a_budget_is_the_last_evaluation_at_or_before_it():
    evaluations = [evaluation(0, 0.0, 0.1), evaluation(100, 5.0, 0.5), evaluation(300, 9.0, 0.2)]
    assert math.isnan(study.value_at(evaluations[1:], "player_steps", 99, "chase"))
    assert study.value_at(evaluations, "player_steps", 99, "chase") == 0.1
    assert study.value_at(evaluations, "player_steps", 100, "chase") == 0.5
    assert study.value_at(evaluations, "player_steps", 10**9, "chase") == 0.2
    assert study.value_at(evaluations, "train_s", 8.9, "chase") == 0.5


def test_the_tables_at_training_seconds_read_each_runs_last_evaluation_before_them():
    def run(*points):  # (player-steps, seconds, win rate against chase) an evaluation
        return {"evaluations": [evaluation(*p) for p in points]}

    progress = {
        "ga": [run((10, 1.0, 0.0), (50, 4.0, 0.5), (90, 10.2, 1.0)),
               run((20, 2.0, 0.5), (60, 6.0, 0.25), (95, 10.1, 0.75))],
        "rl": [run((0, 0.0, 0.0), (4, 10.0, 0.5)), run((0, 0.0, 0.25), (6, 10.4, 0.25))],
    }  # fmt: skip
    tables = study.at_training_time(progress, ["chase"], [1, 5, 10], budget_s=10)
    assert list(tables) == ["1", "5", "10"]
    # 1 s: the GA's second run has no evaluation yet; the RL runs' first ones, at 0 s.
    assert math.isnan(tables["1"]["ga"]["chase"][0])
    assert math.isnan(tables["1"]["ga"]["player_steps_millions"])
    assert tables["1"]["rl"]["chase"][0] == pytest.approx(0.125)
    assert tables["1"]["rl"]["player_steps_millions"] == 0.0
    # 5 s: 4.0 s (0.5) and 2.0 s (0.5): no spread; 30 and 35 player-steps on average.
    assert tables["5"]["ga"]["chase"] == pytest.approx((0.5, 0.5, 0.5))
    assert tables["5"]["ga"]["player_steps_millions"] == pytest.approx(35e-6)
    # The whole budget is each run's last evaluation, though past 10 s: (1 + 0.75) / 2.
    assert tables["10"]["ga"]["chase"][0] == pytest.approx(0.875)
    assert tables["10"]["rl"]["chase"][0] == pytest.approx(0.375)
    assert tables["10"]["rl"]["player_steps_millions"] == pytest.approx(5e-6)
    assert tables["10"]["rl"]["train_s"] == pytest.approx(10.2)
    # An evaluation exactly at a budget counts (4.0 s: 0.5; the other seed's 2.0 s: 0.5);
    # a float budget names its table as written ("4", "2.5").
    tables = study.at_training_time(progress, ["chase"], [4.0, 2.5], budget_s=10)
    assert list(tables) == ["4", "2.5"]
    assert tables["4"]["ga"]["chase"] == pytest.approx((0.5, 0.5, 0.5))
    assert tables["4"]["ga"]["train_s"] == pytest.approx(3.0)
    assert tables["2.5"]["ga"]["chase"][0] == pytest.approx(0.25)  # 1.0 s: 0.0, 2.0 s: 0.5


def test_the_interval_over_seeds_is_student_t_cut_to_the_range():
    # mean 0.4, sd 0.2, t(2) = 4.303: half-width 4.303 * 0.2 / sqrt(3) = 0.4969
    m, lo, hi = study.t_interval([0.2, 0.4, 0.6])
    assert m == pytest.approx(0.4)
    assert lo == 0.0
    assert hi == pytest.approx(0.4 + 0.49688, abs=1e-4)
    # four seeds, t(3) = 3.182, no cut: sd of 1, 2, 3, 4 is 1.291
    m, lo, hi = study.t_interval([1, 2, 3, 4], bounds=(-math.inf, math.inf))
    assert (lo, hi) == pytest.approx((2.5 - 3.182 * 1.2910 / 2, 2.5 + 3.182 * 1.2910 / 2), abs=1e-3)
    assert study.t_interval([0.3]) == (0.3, 0.3, 0.3)
    assert all(math.isnan(x) for x in study.t_interval([0.3, math.nan]))


def test_the_arms_differences_have_welch_intervals():
    # Equal variances and seeds: Welch's df is the pooled t's, 2 x (3 - 1) = 4, t(4) =
    # 2.776; the standard error sqrt(1/3 + 1/3) = 0.8165: half-width 2.2666.
    d, lo, hi = study.welch_interval([1, 2, 3], [2, 3, 4])
    assert (d, lo, hi) == pytest.approx((-1.0, -3.2666, 1.2666), abs=1e-3)
    # Unequal: variances of the means 0.04/3 and 0.01/3, df = 0.01667^2 / (0.01333^2 / 2 +
    # 0.00333^2 / 2) = 2.94, rounded down to 2 (t 4.303); half-width 4.303 x 0.1291.
    d, lo, hi = study.welch_interval([0.2, 0.4, 0.6], [0.1, 0.2, 0.3])
    assert (d, lo, hi) == pytest.approx((0.2, 0.2 - 0.5555, 0.2 + 0.5555), abs=1e-3)
    assert study.welch_interval([0.5, 0.5], [0.2, 0.2]) == pytest.approx((0.3, 0.3, 0.3))
    assert all(math.isnan(x) for x in study.welch_interval([0.5], [0.2, 0.3]))
    assert all(math.isnan(x) for x in study.welch_interval([0.5, math.nan], [0.2, 0.3]))
    table = [{"name": f"{arm}-s{s}", "points_share": v}
             for arm, values in (("ga", [1, 2, 3]), ("rl", [2, 3, 4]), ("bot", [9, 9, 9]))
             for s, v in enumerate(values)] + [{"name": "chase", "points_share": 0.5}]  # fmt: skip
    differences = study.league_differences(table, ["rl", "ga"], [0, 1, 2])
    assert list(differences) == ["rl - ga"]
    assert differences["rl - ga"] == pytest.approx((1.0, -1.2666, 3.2666), abs=1e-3)


def test_bands_start_where_every_seed_has_an_evaluation():
    seeds = [
        {"evaluations": [evaluation(0, 0, 0.0), evaluation(10, 1, 1.0)]},
        {"evaluations": [evaluation(5, 0, 0.5)]},
    ]
    bands = study.curve_bands(seeds, "player_steps", "chase", [0, 5, 10])
    assert bands["x"] == [5.0]  # and not past seed 2's last evaluation, at 5
    assert bands["mean"] == [0.25]


def test_ga_checkpoints_are_log_spaced_hall_of_fame_generations(tmp_path):
    # 100 games a generation, a champion kept every 10th, 1004 generations: the steps
    # of generation g are 6600 x 100 (g + 1).
    (tmp_path / "hall_of_fame").mkdir()
    lines = []
    for g in range(1004):
        lines.append(json.dumps({"generation": g, "games_total": 100 * (g + 1), "wall_s": g / 10}))
        if g % 10 == 0:
            (tmp_path / "hall_of_fame" / f"gen-{g:06d}.json").write_text("{}")
    (tmp_path / "log.jsonl").write_text("\n".join(lines) + "\n")
    points = study.ga_checkpoints(tmp_path, 4, at_most=(6600 * 100 * 555,))
    # targets 100 x 10^(0, 1, 2) and 100 x 1001 games (log-spaced over the kept
    # generations 0..1000): the first kept generations at or beyond them are 0, 10, 100
    # and 1000; generation 550 is the last kept at or below 555 x 100 games; the final
    # champion (champion.json) stands for the last generation, 1003.
    assert [p["generation"] for p in points] == [0, 10, 100, 550, 1000, 1003]
    assert points[1]["player_steps"] == 1100 * study.PLAYER_STEPS_PER_GAME
    assert points[-1]["path"] == str(tmp_path / "champion.json")
    assert points[-1]["player_steps"] == 100_400 * study.PLAYER_STEPS_PER_GAME
    assert points[-1]["train_s"] == pytest.approx(100.3)
    # A training-seconds budget adds the last kept generation at or before it: 33.3 s
    # is generation 333's wall time, so 330 (33.0 s); 33.0 s exactly is 330 too.
    for seconds in (33.3, 33.0):
        points = study.ga_checkpoints(tmp_path, 4, at_most_s=(seconds,))
        assert [p["generation"] for p in points] == [0, 10, 100, 330, 1000, 1003]
    points = study.ga_checkpoints(tmp_path, 4, at_most_s=(32.99,))
    assert [p["generation"] for p in points] == [0, 10, 100, 320, 1000, 1003]


def test_a_curve_ends_where_its_first_run_ends():
    seeds = [{"evaluations": [evaluation(0, 0, 0.2), evaluation(10, 1, 0.4)]},
             {"evaluations": [evaluation(0, 0, 0.0), evaluation(20, 2, 1.0)]}]  # fmt: skip
    bands = study.curve_bands(seeds, "player_steps", "chase", [0, 10, 15, 20])
    assert bands["x"] == [0.0, 10.0]
    assert bands["mean"] == [0.1, 0.2]


def test_the_share_outside_the_lines_matches_the_recorded_positions(tmp_path):
    """play_games(details=True) against the replay's own positions (1 cm) of the same
    game, counted here by hand: the random bot's players wander past the lines."""
    from sos_soccer_env.media.replay import load
    from sos_soccer_env.rl.evaluation import TRAIN_OPTIONS
    from sos_soccer_env.study.league import play_games
    from sos_soccer_env.teams.policies import load_policy

    study.record_replay("random", "chase", 11, tmp_path / "g.json.gz", meta={})
    players = load(tmp_path / "g.json.gz").players  # (frames, 22, 3) from the kick-off
    xy = np.asarray(players)[1:, :, :2]  # the positions after each cycle
    out = (np.abs(xy[..., 0]) > 52.5) | (np.abs(xy[..., 1]) > 34.0)
    by_hand = [out[:, :11].mean(), out[:, 11:].mean()]
    [played] = play_games(
        [(load_policy("random"), load_policy("chase"), 11)], details=True, **TRAIN_OPTIONS
    )
    assert by_hand[0] > 0.01  # the check has something to count
    assert played["outside_share"] == pytest.approx(by_hand, abs=2e-3)
    assert played["counts"][0]["goals"] == played["score"][0]


def test_a_replay_plays_on_one_torch_thread(tmp_path, monkeypatch):
    """An RL arm's replay game runs torch on one thread, as the league's games do: at
    torch's default count it took minutes on a loaded machine (the study's last step)."""
    torch = pytest.importorskip("torch")
    from sos_soccer_env.teams import policies

    seen = []

    class Counting:
        def act(self, obs):
            seen.append(torch.get_num_threads())
            return np.zeros((len(obs), 4), dtype=np.float32)

    monkeypatch.setattr(policies, "load_policy", lambda spec: Counting())
    before = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        study.record_replay("a", "b", 3, tmp_path / "g.json.gz", meta={})
        assert seen and set(seen) == {1}, set(seen)
        assert torch.get_num_threads() == 2  # the caller's count again
    finally:
        torch.set_num_threads(before)


@pytest.mark.parametrize(
    "text, message",
    [
        ("budget_s = 10\n", "no [arms.NAME] tables"),
        ("budgets = 10\n[arms.a]\ntrainer = 'rl'\n", "unknown setting(s) ['budgets']"),
        ("[arms.a]\ntrainer = 'ppo'\n", "trainer = one of ['evolve', 'rl']"),
        ("[arms.a]\ntrainer = 'rl'\nflags = []\n", "unknown key(s) ['flags']"),
        ("seeds = []\n[arms.a]\ntrainer = 'rl'\n", "must be a non-empty list of distinct"),
        ("seeds = [1, 1]\n[arms.a]\ntrainer = 'rl'\n", "got [1, 1]"),
        ("budget_s = 0\n[arms.a]\ntrainer = 'rl'\n", "budget_s must be a number > 0"),
        ("parallel = 0\n[arms.a]\ntrainer = 'rl'\n", "parallel must be an integer >= 1"),
        ("[arms.a]\ntrainer = 'rl'\n[quick]\nseed = 1\n", "unknown [quick] setting(s) ['seed']"),
        ("seeds = [\n", "not valid TOML"),
        ("budget_s = true\n[arms.a]\ntrainer = 'rl'\n", "budget_s must be a number > 0"),
        ("rl_args = '--x'\n[arms.a]\ntrainer = 'rl'\n", "rl_args must be a list of strings"),
        ("[quick]\nparallel = 0\n[arms.a]\ntrainer = 'rl'\n", "[quick] parallel must be"),
        ("reference = 'r=evolved:no/such.json'\n[arms.a]\ntrainer = 'rl'\n",
         "reference: team 'r=evolved:"),
        ("behaviour_opponent = 'chaser'\n[arms.a]\ntrainer = 'rl'\n", "unknown policy 'chaser'"),
        ("run_arms = ['b']\n[arms.a]\ntrainer = 'rl'\n", "run_arms names no arm ['b']; the arms"),
        ("[quick]\nrun_arms = ['b']\n[arms.a]\ntrainer = 'rl'\n", "[quick] run_arms names no arm"),
        ("compare_at_s = [60, 0]\n[arms.a]\ntrainer = 'rl'\n",
         "compare_at_s must be a list of numbers > 0"),
        ("budget_s = 60\ncompare_at_s = [30, 90]\n[arms.a]\ntrainer = 'rl'\n",
         "compare_at_s [90] beyond budget_s 60"),
        ("compare_at_s = [30, 30.0]\n[arms.a]\ntrainer = 'rl'\n", "names a budget twice"),
    ],
)
def test_a_bad_config_is_one_line_naming_what_is_allowed(tmp_path, capsys, text, message):
    path = tmp_path / "study.toml"
    path.write_text(text)
    # In process (the command line is main(); a subprocess each cost seconds of imports).
    assert study.main([str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


def test_files_in_a_config_are_relative_to_it_from_any_directory(tmp_path, monkeypatch):
    """sos-study docs/evolved-vs-rl/X.toml run from another directory read
    ``evolved:docs/...`` relative to that directory and failed ("cannot read None:
    None"); now every file the config names is read relative to the config file."""
    (tmp_path / "teams").mkdir()
    champion = (ROOT / "docs" / "champions" / "default.json").read_text()
    (tmp_path / "teams" / "mine.json").write_text(champion)
    (tmp_path / "configs").mkdir()
    config_file = tmp_path / "configs" / "study.toml"
    config_file.write_text(
        "reference = 'mine=evolved:../teams/mine.json'\n"
        "league_extra = ['evolved:../teams/mine.json', 'chase']\n"
        "[arms.a]\ntrainer = 'evolve'\nargs = ['--config', 'game.toml', '--preset', 'chase']\n"
    )
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    config = study.load_config(Path("..") / "configs" / "study.toml")
    assert config["reference"] == f"mine=evolved:{Path('..') / 'teams' / 'mine.json'}"
    assert config["league_extra"] == [f"evolved:{Path('..') / 'teams' / 'mine.json'}", "chase"]
    assert config["arms"]["a"]["args"] == ["--config", str(Path("..") / "configs" / "game.toml"),
                                           "--preset", "chase"]  # fmt: skip
    study.check_teams(config)  # every team loads from here


def test_a_team_that_cannot_be_read_names_its_path_and_its_setting(tmp_path, capsys):
    config_file = tmp_path / "study.toml"
    config_file.write_text("league_extra = ['x=evolved:gone.json']\n[arms.a]\ntrainer = 'evolve'\n")
    assert study.main([str(config_file), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"league_extra: team 'x=evolved:{tmp_path / 'gone.json'}': cannot read " in err
    assert f"cannot read {tmp_path / 'gone.json'}: " in err and "None" not in err
    assert err.count("\n") == 1


def test_the_command_line_refuses_a_bad_config_without_a_traceback(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text("budget_s = 0\n[arms.a]\ntrainer = 'rl'\n")
    command = [sys.executable, "-m", "sos_soccer_env.study.evolved_vs_rl", str(path), "--out",
               str(tmp_path / "out")]  # fmt: skip
    p = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    assert "budget_s must be a number > 0" in p.stderr and "Traceback" not in p.stderr


@pytest.mark.parametrize(
    "config, arms",
    [(CONFIG, ARMS), (CURRENT_CONFIG, CURRENT_ARMS), (THIRTY_CONFIG, CURRENT_ARMS)],
)
def test_the_committed_config_is_valid_with_and_without_quick(config, arms):
    full = study.load_config(config)
    quick = study.load_config(config, quick=True)
    assert set(full["arms"]) == arms
    assert len(full["seeds"]) >= 3 and full["budget_s"] >= 300
    assert quick["budget_s"] < 10 and set(quick["arms"]) == QUICK_ARMS
    assert all(quick["arms"][a] == full["arms"][a] for a in QUICK_ARMS)


def test_the_thirty_minute_study_is_the_second_at_30_minutes_on_fresh_games():
    thirty = study.load_config(THIRTY_CONFIG)
    second = study.load_config(CURRENT_CONFIG)
    assert thirty["budget_s"] == 30 * 60 and thirty["seeds"] == second["seeds"]
    # The same arms with the same flags, trained and measured against the same teams.
    assert thirty["arms"] == second["arms"]
    for key in ("ladder", "reference", "eval_seeds", "behaviour_opponent", "parallel"):
        assert thirty[key] == second[key], key
    # Its league and behaviour games are on seeds the second study never played.
    for first, count in (("league_first_seed", "league_seeds"),
                         ("behaviour_first_seed", "behaviour_seeds")):  # fmt: skip
        mine = range(thirty[first], thirty[first] + thirty[count])
        theirs = range(second[first], second[first] + second[count])
        assert not set(mine) & set(theirs), first
    # Every extra league team is a committed file that loads.
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("torchrl")
    study.check_teams(thirty)


def test_quick_study_end_to_end_and_a_second_sitting_trains_nothing(tmp_path):
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("torchrl")
    pytest.importorskip("matplotlib")
    out = tmp_path / "study"
    command = [
        sys.executable,
        "-m",
        "sos_soccer_env.study.evolved_vs_rl",
        str(THIRTY_CONFIG),
        "--out",
        str(out),
        "--quick",
    ]
    first = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr[-3000:]
    assert first.stderr.count("sos-study: training") == 4  # 4 arms x 1 seed
    result = json.loads((out / "study.json").read_text())
    assert set(result["final"]) == QUICK_ARMS
    for arm, runs in result["progress"].items():
        for run in runs:
            assert run["evaluations"], arm
            kind, path = run["best"].split(":", 1)
            assert kind == {"ga": "evolved", "ippo": "ppo", "mappo": "mappo"}[arm.split("-")[0]]
            assert Path(path).parent == out / "best" and Path(path).exists()
        # The GA's budget: its log's wall time just past the 3 s (one generation's worth).
        if arm.startswith("ga"):
            log = (out / "runs" / f"{arm}-s0" / "log.jsonl").read_text().splitlines()
            assert 3.0 <= json.loads(log[-1])["wall_s"] < 3.0 + 2.0
    # Player-steps: an RL timestep is one learner player-cycle (both teams: twice that);
    # a GA generation's games are 300 cycles x 22 players each.
    ippo = json.loads((out / "runs" / "ippo-s0" / "run.json").read_text())
    [ippo_run] = [r for r in result["progress"]["ippo"] if r["seed"] == 0]
    assert ippo_run["final_player_steps"] == 2 * ippo["timesteps"] > 0
    ga_log = (out / "runs" / "ga-chase-s0" / "log.jsonl").read_text().splitlines()
    [ga_run] = [r for r in result["progress"]["ga-chase"] if r["seed"] == 0]
    assert ga_run["final_player_steps"] == json.loads(ga_log[-1])["games_total"] * 300 * 22
    # The RL runs' budget is training time: the wall time less the evaluations.
    curves = [json.loads(x) for x in (out / "runs" / "mappo-s0" / "curves.jsonl").open()]
    assert curves[-1]["train_s"] >= 3.0
    assert curves[-1]["wall_s"] - curves[-1]["train_s"] > 0  # the evaluations before it
    assert curves[-1]["train_s"] < 3.0 + 10.0  # stopped soon after the budget
    # A fresh GA run's recorded command starts it; only a resumed one says --resume.
    recorded = json.loads((out / "runs" / "ga-paper-s0" / "study-run.json").read_text())
    assert "--resume" not in recorded["command"] and recorded["budget_s"] == 3
    league = json.loads((out / "league.json").read_text())
    names = {r["name"] for r in league["table"]}
    assert {"ga-paper-s0", "mappo-s0", "chase", "passing", "reference"} <= names
    assert abs(sum(r["alpha_rank"] for r in league["table"]) - 1.0) < 1e-6
    report = (out / "report.md").read_text()
    for arm in result["final"]:
        assert f"| {arm} |" in report
        assert (out / "replays" / f"{arm}.html").stat().st_size > 10_000
    assert (out / "curves.png").exists()
    # The tables at the [quick] table's training seconds, a row an arm; at 3 s (the
    # budget) each run's last evaluation, as in the end-of-budget table.
    for budget in ("1.5", "3"):
        assert f"## At {budget} training seconds" in report
        assert set(result["equal_training_s"][budget]) == QUICK_ARMS
    for arm in QUICK_ARMS:  # read at or before 1.5 s of training (nan: none by then)
        seconds = result["equal_training_s"]["1.5"][arm]["train_s"]
        assert math.isnan(seconds) or seconds <= 1.5
    for arm in QUICK_ARMS:
        at_end = result["equal_training_s"]["3"][arm]
        assert at_end["chase"] == result["final"][arm]["chase"]
        assert at_end["player_steps_millions"] == result["final"][arm]["player_steps_millions"]
    # Another budget in the same directory is refused before any training.
    other = tmp_path / "other.toml"
    # Beside the study's own config in effect: its files named from the docs folder.
    text = THIRTY_CONFIG.read_text().replace("../", f"{THIRTY_CONFIG.parent.parent}/")
    other.write_text(text.replace("budget_s = 3\n", "budget_s = 4\n"))
    refused = subprocess.run([*command[:3], str(other), *command[4:]], cwd=ROOT,
                             capture_output=True, text=True, timeout=120)  # fmt: skip
    assert refused.returncode == 2 and "was started with" in refused.stderr
    # The arms' differences: one seed an arm has no interval.
    assert "| ga-paper - ga-chase | - | - |" in report
    assert all(math.isnan(x) for x in result["league_differences"]["ga-paper - mappo"])
    # --report-only rewrites the report from study.json and league.json, measuring nothing;
    # another config's study is refused, the files left as they were.
    (out / "report.md").unlink()
    rewrite = subprocess.run([*command, "--report-only"], cwd=ROOT, capture_output=True,
                             text=True, timeout=120)  # fmt: skip
    assert rewrite.returncode == 0, rewrite.stderr[-3000:]
    assert "sos-study: training" not in rewrite.stderr and "league" not in rewrite.stderr
    assert (out / "report.md").read_text() == report
    study_json = (out / "study.json").read_text()
    refused = subprocess.run([*command[:3], str(other), *command[4:], "--report-only"],
                             cwd=ROOT, capture_output=True, text=True, timeout=120)  # fmt: skip
    assert refused.returncode == 2 and "holds a study of" in refused.stderr
    assert (out / "study.json").read_text() == study_json
    empty = subprocess.run([*command[:4], "--out", str(tmp_path / "none"), "--report-only"],
                           cwd=ROOT, capture_output=True, text=True, timeout=120)  # fmt: skip
    assert empty.returncode == 2 and "needs a measured study" in empty.stderr
    # A second sitting: every run is finished, so nothing trains and the report is remade.
    # A GA run whose finish was not recorded resumes from its checkpoint, budget spent.
    # So does an RL run, from its last evaluation (sos-baselines --resume).
    (out / "runs" / "ga-paper-s0" / "study-run.json").unlink()
    (out / "runs" / "ippo-s0" / "study-run.json").unlink()
    log_before = (out / "runs" / "ga-paper-s0" / "log.jsonl").read_text()
    ippo_before = json.loads((out / "runs" / "ippo-s0" / "run.json").read_text())
    second = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert second.returncode == 0, second.stderr[-3000:]
    assert second.stderr.count("sos-study: training") == 2
    assert (out / "runs" / "ga-paper-s0" / "log.jsonl").read_text() == log_before
    for name in ("ga-paper-s0", "ippo-s0"):
        assert "--resume" in json.loads((out / "runs" / name / "study-run.json").read_text())[
            "command"]  # fmt: skip
    ippo_after = json.loads((out / "runs" / "ippo-s0" / "run.json").read_text())
    # The budget was spent: at most one more step of the 2 matches x 11 players.
    assert 0 <= ippo_after["timesteps"] - ippo_before["timesteps"] <= 22

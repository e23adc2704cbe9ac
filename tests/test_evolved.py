"""Evolved teams in Python: the sos-evolve CLI, EvolvedTeam, and the same game in both."""

import gzip
import json
import subprocess
import sys

import numpy as np
import pytest

import sos_soccer_env
from sos_soccer_env import cli
from sos_soccer_env.envs.parallel import play_game
from sos_soccer_env.teams.policies import EvolvedTeam, Policy, load_policy


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    code = cli.main(
        [
            "train",
            "--population",
            "8",
            "--generations",
            "12",
            "--seed",
            "3",
            "--out",
            str(out),
            "-q",
        ]
        + ["--hall-of-fame-interval", "5", "--force"]
    )
    assert code == 0
    return out


def test_train_writes_champion_log_and_hall_of_fame(run_dir):
    assert (run_dir / "champion.json").is_file()
    lines = (run_dir / "log.jsonl").read_text().splitlines()
    assert len(lines) == 12
    first = json.loads(lines[0])
    assert first["games"] == 12  # Swiss, n = 8: 3 rounds of 4 games
    assert sorted(p.name for p in (run_dir / "hall_of_fame").iterdir())[:2] == [
        "gen-000000.json",
        "gen-000005.json",
    ]


def sos_evolve(*args):
    done = subprocess.run(
        [sys.executable, "-m", "sos_soccer_env.cli", *args], capture_output=True, text=True
    )
    return done.returncode, done.stdout, done.stderr


@pytest.mark.parametrize("seed", [0, 4])
def test_python_plays_the_same_game_as_sos_evolve_play(run_dir, tmp_path, seed):
    champion = run_dir / "champion.json"
    first = run_dir / "hall_of_fame" / "gen-000000.json"
    config = {"noise": True, "start_jitter": 1.0}
    (tmp_path / "match.json").write_text(json.dumps(config))
    code, out, err = sos_evolve(
        "play", str(champion), str(first), "--seed", str(seed), "--json",
        "--match-config", str(tmp_path / "match.json"),
    )  # fmt: skip
    assert code == 0, err
    rust = json.loads(out)["result"]
    python = play_game(EvolvedTeam.load(champion), EvolvedTeam.load(first), seed=seed, **config)
    assert [python["score"]["home"], python["score"]["away"]] == rust["score"]
    assert [python["fitness"]["home"], python["fitness"]["away"]] == rust["fitness"]
    assert python["guidelines"]["home"] == rust["counts"][0]


def test_policy_protocol_and_reset_semantics(run_dir):
    team = EvolvedTeam.load(run_dir / "champion.json")
    assert isinstance(team, Policy)
    assert isinstance(sos_soccer_env.make_bot("chase"), Policy)
    env = sos_soccer_env.parallel_env()
    obs, _ = env.reset(seed=0)
    home = np.stack([obs[f"home_{i}"] for i in range(11)])
    first = team.act(home)
    assert first.shape == (11, 4) and first.dtype == np.float32
    second = team.act(home)
    team.reset()
    again = team.act(home)
    np.testing.assert_array_equal(first, again)  # reset clears the recurrent state
    assert not np.array_equal(first, second) or team.hidden == 0
    # Normalized envs: the policy converts units and stays inside the action space.
    norm = EvolvedTeam.load(run_dir / "champion.json", normalize=True)
    nenv = sos_soccer_env.parallel_env(normalize=True)
    nobs, _ = nenv.reset(seed=0)
    acts = norm.act(np.stack([nobs[f"home_{i}"] for i in range(11)]))
    assert all(nenv.action_space("home_0").contains(a) for a in acts)
    small = EvolvedTeam.load(run_dir / "champion.json", players=3)
    assert small.act(np.zeros((3, 13), np.float32)).shape == (3, 4)


def test_load_policy_specs(run_dir):
    assert isinstance(load_policy(f"evolved:{run_dir / 'champion.json'}"), EvolvedTeam)
    assert load_policy("still").name == "still"
    with pytest.raises(ValueError, match="unknown policy 'goalkeeper'"):
        load_policy("goalkeeper")


def test_bad_genomes_and_shapes(run_dir, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "sos-soccer-genome", "version": 1, "shape": ')
    with pytest.raises(ValueError, match="bad.json"):
        EvolvedTeam.load(bad)
    with pytest.raises(FileNotFoundError, match="missing.json does not exist"):
        EvolvedTeam.load(tmp_path / "missing.json")
    # A replay, or any binary file, is named for what it is, with what a genome file is.
    gz = tmp_path / "game.json.gz"
    gz.write_bytes(gzip.compress(b'{"format": "sos-soccer-replay"}'))
    with pytest.raises(ValueError, match=r"game.json.gz is gzip-compressed .*champion.json"):
        EvolvedTeam.load(gz)
    raw = tmp_path / "model.zip"
    raw.write_bytes(bytes(range(256)))
    with pytest.raises(ValueError, match=r"model.zip is a binary file, not a genome file"):
        EvolvedTeam.load(raw)
    replay = tmp_path / "game.json"
    replay.write_text('{"format": "sos-soccer-replay", "version": 2}')
    with pytest.raises(ValueError, match=r"not a sos-evolve genome.*a genome file is the JSON"):
        EvolvedTeam.load(replay)
    team = EvolvedTeam.load(run_dir / "champion.json")
    with pytest.raises(ValueError, match=r"expected \(11, 13\)"):
        team.act(np.zeros((10, 13), np.float32))
    with pytest.raises(ValueError, match="1..=30"):
        EvolvedTeam.load(run_dir / "champion.json", players=0)


def test_cli_errors_and_replay(run_dir, tmp_path):
    code, _, err = sos_evolve("train", "--population", "1")
    assert code != 0 and "population" in err
    replay = tmp_path / "game.replay.json.gz"
    code, _, err = sos_evolve(
        "play", str(run_dir / "champion.json"), str(run_dir / "champion.json"),
        "--replay", str(replay),
    )  # fmt: skip
    assert code == 0, err
    code, out, err = sos_evolve("replay", str(replay), "--html", str(tmp_path / "game.html"))
    assert code == 0, err
    assert "re-simulated bit for bit" in out
    assert (tmp_path / "game.html").stat().st_size > 10_000
    code, out, err = sos_evolve("games", "--population", "20", "--generations", "5000")
    assert code == 0 and "250 000" in out and "74%" in out


def test_plot_subcommand(run_dir, tmp_path):
    assert cli.main(["tournament", str(run_dir)]) == 0
    assert cli.main(["plot", str(run_dir), "--out", str(tmp_path)]) == 0
    assert {"tournament.png", "guidelines.png", "games.png"} <= {p.name for p in tmp_path.iterdir()}


def test_help_is_complete_in_the_console_script():
    # `plot` and `train --plot` are parsed by the same clap definition as the rest.
    code, out, err = sos_evolve("plot", "--help")
    assert code == 0, err
    assert "<RUN_DIR>" in out and "--out <DIR>" in out
    code, out, err = sos_evolve("train", "--help")
    assert code == 0, err
    for flag in ("--plot", "--executor", "--address", "--games-per-task", "--resume", "--config"):
        assert flag in out
    code, _, err = sos_evolve("plot")
    assert code == 2 and "<RUN_DIR>" in err
    code, _, err = sos_evolve("train", "--generations", "-5")
    assert code == 2 and "expected an integer >= 1" in err


def test_train_plot_prints_where_everything_is(tmp_path):
    run = tmp_path / "run"
    code, out, err = sos_evolve(
        "train", "--population", "4", "--generations", "2", "--hidden", "1",
        "--hall-of-fame-interval", "1", "--out", str(run), "--quiet", "--plot",
    )  # fmt: skip
    assert code == 0, err
    assert (run / "tournament.json").is_file()
    assert {"tournament.png", "guidelines.png", "games.png"} <= {
        p.name for p in (run / "plots").iterdir()
    }
    for line in (
        f"champion:     {run / 'champion.json'}",
        f"hall of fame: {run / 'hall_of_fame'} (ranked in {run / 'tournament.json'})",
        f"plots:        {run / 'plots'}",
    ):
        assert line in out

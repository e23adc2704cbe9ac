"""benchmarks/academy.py in its quick mode (issue 40, item 4): each learner is trained by
its CLI on the scenario, and each cell's successes are the kept team's fresh games played
again here one by one."""

import importlib.util
import json
from pathlib import Path

import pytest
from trainer_binary import trainer_binary

from sos_soccer_env.envs.parallel import play_game
from sos_soccer_env.study.league import load_team

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = "penalty-empty-goal"  # 1 v 1 against still, the learner home


def academy():
    spec = importlib.util.spec_from_file_location("academy", ROOT / "benchmarks" / "academy.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_quick_table_trains_each_learner_and_counts_fresh_successes(tmp_path, monkeypatch):
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("torchrl")
    monkeypatch.setenv("SOS_EVOLVE", str(trainer_binary()))
    module = academy()
    argv = ["--quick", "--out", str(tmp_path), "--scenarios", SCENARIO, "--seeds", "3"]
    assert module.main(argv) == 0
    cells = json.loads((tmp_path / "academy.json").read_text())
    assert [(c["learner"], c["seed"]) for c in cells] == [
        ("chase", None),
        ("positional", None),
        ("ga", 3),
        ("mappo", 3),
        ("ippo", 3),
    ]
    bot = load_team("still")
    for c in cells:
        assert c["scenario"] == SCENARIO and c["games"] == 4
        team = load_team(c["team"], players=1)
        led = 0
        for seed in range(module.FIRST_EVAL_SEED, module.FIRST_EVAL_SEED + 4):
            result = play_game(team, bot, seed=seed, scenario=SCENARIO, noise=True)
            led += result["score"]["home"] > result["score"]["away"]
        assert c["successes"] == led, c
    # The runs were the scenario's, trained by the CLIs.
    config = (tmp_path / "runs" / f"{SCENARIO}-ga-s3" / "config.toml").read_text()
    assert "seed = 3" in config
    args = json.loads((tmp_path / "runs" / f"{SCENARIO}-mappo-s3" / "args.json").read_text())
    assert (args["scenario"], args["algo"], args["seed"]) == (SCENARIO, "mappo", 3)
    table = (tmp_path / "academy.md").read_text().splitlines()
    assert table[0] == "| scenario | `chase` | `positional` | GA | MAPPO | IPPO |"
    assert table[2].startswith(f"| `{SCENARIO}` | ")
    # Played cells are kept: a second call trains and plays nothing again.
    stamp = (tmp_path / "cells" / f"{SCENARIO}-ga-s3.json").stat().st_mtime_ns
    assert module.main(argv) == 0
    assert (tmp_path / "cells" / f"{SCENARIO}-ga-s3.json").stat().st_mtime_ns == stamp


def test_the_wilson_interval_matches_its_formula_by_hand():
    wilson = academy().wilson
    # 8 of 10: centre (0.8 + 1.96^2/20) / (1 + 1.96^2/10) = 0.7220..., half-width 0.2287...
    p, lo, hi = wilson(8, 10)
    assert p == 0.8
    assert abs(lo - 0.4902) < 1e-3 and abs(hi - 0.9433) < 1e-3
    assert wilson(0, 4)[1] == 0.0 and wilson(4, 4)[2] == 1.0

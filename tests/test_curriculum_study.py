"""benchmarks/curriculum.py in its quick mode: the runs it trains are the arms' commands,
and its table reads their logs and held-out games (issue 40, item 3)."""

import importlib.util
import json
import os
from pathlib import Path

import tomllib
from trainer_binary import trainer_binary

ROOT = Path(__file__).resolve().parents[1]


def study():
    spec = importlib.util.spec_from_file_location(
        "curriculum_study", ROOT / "benchmarks" / "curriculum.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_quick_mode_trains_each_arm_and_tables_its_held_out_games(tmp_path, monkeypatch):
    monkeypatch.setenv("SOS_EVOLVE", str(trainer_binary()))
    module = study()
    assert module.main(["--quick", "--out", str(tmp_path), "--seeds", "4", "5"]) == 0
    results = json.loads((tmp_path / "curriculum.json").read_text())
    assert list(results) == list(module.ARMS)
    for arm, (_, flags) in module.ARMS.items():
        (seed,) = results[arm]  # quick: the first seed only
        assert seed == "4"
        run = tmp_path / f"{arm}-s4"
        config = tomllib.loads((run / "config.toml").read_text())
        assert config["generations"] == 2 and config["seed"] == 4
        wanted = flags[1].split(",") if flags else []
        assert config.get("curriculum", {}).get("scenarios", []) == wanted
        lines = [json.loads(line) for line in (run / "log.jsonl").read_text().splitlines()]
        # The generation the full game began at, read from the log here.
        row = results[arm][seed]
        own_game = [line["generation"] for line in lines if "stage" not in line]
        assert row["full_game_from"] == (own_game[0] if own_game else None)
        passed = [line for line in lines if "advanced" in line and "out_of_patience" not in line]
        assert row["scenarios_passed"] == len(passed)
        if not wanted:
            assert row["full_game_from"] == 0
        for bot, record in row["evaluation"].items():
            assert record["games"] == 4, bot  # 2 seeds, both sides
            assert sum(record["by_goals"]) == 4
            assert 0 <= record["wins"] <= 4
    table = (tmp_path / "curriculum.md").read_text().splitlines()
    assert len(table) == 2 + len(module.ARMS)
    assert table[2].startswith("| no curriculum | ")
    # Finished runs are reused: a second call trains nothing and gives the same table.
    stamp = os.stat(tmp_path / "pen-s4" / "checkpoint.json").st_mtime_ns
    assert module.main(["--quick", "--out", str(tmp_path), "--seeds", "4"]) == 0
    assert os.stat(tmp_path / "pen-s4" / "checkpoint.json").st_mtime_ns == stamp
    assert (tmp_path / "curriculum.md").read_text().splitlines() == table

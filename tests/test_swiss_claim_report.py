"""The Swiss-claim study in its CI size: `sos-evolve experiment` on a tiny
config of both games, every arm of docs/swiss-claim.md, then the report's
figures and tables from docs/swiss_claim_figures.py (the code path of the full
study, minutes instead of an hour)."""

import subprocess
import sys
from pathlib import Path

import pytest
from trainer_binary import trainer_binary

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "docs" / "swiss_claim_figures.py"

CONFIG = """
out_dir = "{out}"
population = 6
generations = 3
rankings = ["swiss", "round-robin", "random-pairing", "trueskill"]
seeds = [1, 2, 3]
hidden = 1
threads = 1
snapshots = [0, 2]
[accuracy]
arms = ["swiss", "round-robin", "random-pairing", "trueskill"]
trials = 1
reference_round_robins = 2
[outcome]
games_per_side = 1
curve_points = 3
[match]
players_per_team = 3
max_cycles = 40
noise = {noise}
start_jitter = {jitter}
"""


def test_tiny_study_of_both_games_makes_the_report(tmp_path):
    pytest.importorskip("matplotlib")
    results = []
    for game, noise, jitter in [("noisy", "true", 2.0), ("noiseless", "false", 0.0)]:
        out = tmp_path / "runs" / game
        config = tmp_path / f"{game}.toml"
        config.write_text(CONFIG.format(out=out, noise=noise, jitter=jitter))
        subprocess.run(
            [str(trainer_binary()), "experiment", "--quiet", str(config)],
            check=True,
            capture_output=True,
            timeout=300,
        )
        dest = tmp_path / "results" / game
        subprocess.run([sys.executable, str(SCRIPT), "--import", str(out), str(dest)], check=True)
        results.append(dest)
    images = tmp_path / "images"
    p = subprocess.run(
        [sys.executable, str(SCRIPT), "--images", str(images), *map(str, results)],
        check=True,
        capture_output=True,
        text=True,
        timeout=300,
    )
    for name in ["figure-5", "accuracy", "accuracy-per-game", "cross-tournament", "progress"]:
        assert (images / f"swiss-claim-{name}.png").stat().st_size > 10_000, name
    text = p.stdout
    assert "### population 6, noisy game" in text and "### population 6, noiseless game" in text
    # Population 6: 3 rounds of 3 games; the per-game table has one row a round.
    for games in (3, 6, 9):
        assert f"\n| {games} | " in text, games
    assert "one round robin (15 games): tau-b" in text
    assert "TrueSkill pairing minus Swiss" in text
    # Every interval is a [low, high] pair around its mean.
    assert text.count("[") > 40


def test_bad_arguments_are_one_line_not_a_traceback(tmp_path):
    """--help is the usage; a directory without the result files, or --import from one,
    is one line naming what is missing, before any figure is drawn."""
    run = lambda *a: subprocess.run(  # noqa: E731
        [sys.executable, str(SCRIPT), *map(str, a)], capture_output=True, text=True, timeout=120
    )
    p = run("--help")
    assert p.returncode == 0 and "--import OUT_DIR RESULTS_DIR" in p.stdout, p.stdout
    images = tmp_path / "images"
    t = tmp_path
    bad = [(t / "no",), ("--images", images, t), ("--import", t, t / "d")]
    for args in bad:
        p = run(*args)
        assert p.returncode == 2, (args, p.stderr)
        assert "Traceback" not in p.stderr and "no experiment.toml" in p.stderr, (args, p.stderr)
    assert not images.exists()
    p = run("--import", tmp_path)
    assert p.returncode == 2 and "exactly one RESULTS_DIR" in p.stderr, p.stderr

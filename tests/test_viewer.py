"""The web replay viewer, in headless Chromium (Debian: apt-get install -y chromium).

The page is opened from disk (no server, no network). Each check loads it
with a URL fragment (#cycle=N, #scrub=N, #play=1) and reads what the page
shows: the DOM after load (--dump-dom), Chromium's console log on stderr, and
a screenshot.
"""

from __future__ import annotations

import html
import json
import os
import re
import shutil
import subprocess

import numpy as np
import pytest

from sos_soccer_env.media.replay import record_game

BROWSERS = ("chromium", "chromium-browser", "chromium-headless-shell", "google-chrome")
BROWSER = next((shutil.which(b) for b in BROWSERS if shutil.which(b)), None)

# Locally the browser tests skip without Chromium; in CI (CI=true) a missing browser fails them.
pytestmark = pytest.mark.skipif(
    BROWSER is None and not os.environ.get("CI"),
    reason="headless Chromium not found (Debian: apt-get install -y chromium); CI installs it",
)


def _chromium(*args: str, timeout: float = 90) -> subprocess.CompletedProcess:
    cmd = [
        BROWSER,
        "--headless",
        "--no-sandbox",  # CI runs as root
        "--disable-gpu",
        "--no-first-run",
        "--disable-extensions",
        "--enable-logging=stderr",
        "--v=0",
        *args,
    ]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False)


def _console(stderr: str) -> list[str]:
    """What the page wrote to the console (Chromium logs it as CONSOLE lines)."""
    return [line for line in stderr.splitlines() if "CONSOLE" in line]


def _dump(url: str, *extra: str) -> tuple[dict, str, list[str]]:
    out = _chromium("--dump-dom", *extra, url)
    assert out.returncode == 0, out.stderr[-2000:]
    m = re.search(r'<pre id="state">(.*?)</pre>', out.stdout, re.S)
    assert m, "the page has no state element: it did not run"
    return json.loads(html.unescape(m.group(1))), out.stdout, _console(out.stderr)


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    d = tmp_path_factory.mktemp("viewer")
    replay = record_game(d / "game.json.gz", home="chase", away="random", seed=3)
    out = replay.write_html(d / "game.html")
    return replay, out


def test_the_page_is_one_self_contained_file(page):
    _, path = page
    text = path.read_text()
    assert "<script src" not in text and "<link" not in text
    assert "http://" not in text and "https://" not in text
    assert path.stat().st_size < 400_000


def test_loads_without_console_errors_and_shows_the_kick_off(page):
    replay, path = page
    state, dom, console = _dump(path.as_uri())
    assert console == [], console
    assert re.search(r'<div id="errors" hidden="">\s*</div>', dom), "the page caught an error"
    assert state["errors"] == []
    assert state["cycle"] == 0 and state["cycles"] == 300 and state["score"] == [0, 0]
    assert state["playing"] is False
    assert '<span id="home-name">chase</span>' in dom


@pytest.mark.parametrize("how", ["cycle", "scrub"])
def test_scrubbing_to_a_cycle_shows_its_score_and_positions(page, how):
    replay, path = page
    goals = [e["cycle"] for e in replay.events if e["kind"] == "goal"]
    assert goals, "the recorded game has a goal"
    cycle = goals[0] + 3
    state, dom, console = _dump(f"{path.as_uri()}#{how}={cycle}")
    assert console == []
    assert state["cycle"] == cycle
    assert state["score"] == list(replay.score[cycle]) and sum(state["score"]) >= 1
    score_text = re.search(r'<span id="score">(.*?)</span>', dom).group(1)
    assert score_text == f"{replay.score[cycle][0]} - {replay.score[cycle][1]}"
    assert f'<span id="cycle">cycle {cycle} / 300</span>' in dom
    got = np.array([[p["x"], p["y"], p["dir"]] for p in state["players"]])
    np.testing.assert_allclose(got, replay.players[cycle], atol=1e-4)
    np.testing.assert_allclose(state["ball"], replay.ball[cycle], atol=1e-4)
    assert [p["agent"] for p in state["players"]][:2] == ["home_0", "home_1"]
    clock = cycle * 200 // 100
    assert state["clock"] == f"{clock // 600}:{clock % 600 // 10:02d}.{clock % 10}"


def test_playing_advances_the_game(page):
    _, path = page
    state, _, console = _dump(
        f"{path.as_uri()}#cycle=10&play=1&speed=4", "--virtual-time-budget=2000"
    )
    assert console == []
    # 2 s of page time at 4x is 40 cycles of 200 ms; allow for a slow start.
    assert 30 <= state["cycle"] <= 70 and state["speed"] == 4 and state["playing"]


def test_a_screenshot_is_not_blank(page, tmp_path):
    from PIL import Image

    _, path = page
    shot = tmp_path / "shot.png"
    out = _chromium(f"--screenshot={shot}", "--window-size=1200,900", f"{path.as_uri()}#cycle=150")
    assert out.returncode == 0 and shot.exists(), out.stderr[-2000:]
    assert _console(out.stderr) == []
    img = np.asarray(Image.open(shot).convert("RGB")).astype(np.float64)
    assert img.shape[0] >= 800 and img.shape[1] >= 1100
    assert img.std() > 20, "the screenshot is nearly one colour"
    # Grass, a red and a blue player are on it.
    px = img.reshape(-1, 3)
    red = ((px[:, 0] > 190) & (px[:, 1] < 80) & (px[:, 2] < 80)).sum()
    blue = ((px[:, 2] > 190) & (px[:, 0] < 70)).sum()
    green = ((px[:, 1] > 120) & (px[:, 0] < 90) & (px[:, 2] < 90)).sum()
    # (11 discs of about 10 px radius each, less outlines, numbers and heading ticks.)
    assert red > 300 and blue > 300 and green > 0.3 * len(px)


def test_players_are_numbered_like_agents_and_the_margin_is_on_screen(page):
    replay, path = page
    state, _, console = _dump(f"{path.as_uri()}#cycle=5")
    assert console == []
    players = state["players"]
    n = len(players) // 2
    # Numbered 0..n-1 in each team, as agents (home_0) and events (player 0) are.
    assert [p["number"] for p in players] == list(range(n)) * 2
    assert [p["agent"] for p in players][n] == "away_0"
    view = state["view"]
    field = replay.config["field"]
    # A player standing at the margin's edge is drawn whole, heading tick included.
    assert view["margin"] == field["player_margin"] == 5
    assert view["half_length"] >= field["length"] / 2 + view["margin"] + view["player_reach"]
    assert view["half_width"] >= field["width"] / 2 + view["margin"] + view["player_reach"]


@pytest.mark.parametrize("size", ["1200,800", "1366,768", "1920,1080"])
def test_the_controls_are_on_screen_on_a_laptop_window(page, size):
    _, path = page
    state, _, console = _dump(path.as_uri(), f"--window-size={size}")
    assert console == []
    height = int(size.split(",")[1])
    assert 0 < state["window_height"] <= height
    assert state["controls_bottom"] <= state["window_height"], state


def test_a_scenario_with_unequal_teams_shows_each_side_and_ends_early(tmp_path):
    # 3 v 2 (3v1-keeper): three home agents, two away, numbered in each team.
    replay = record_game(tmp_path / "academy.json", home="chase", away="positional", seed=1,
                         scenario="3v1-keeper")  # fmt: skip
    path = replay.write_html(tmp_path / "academy.html")
    state, dom, console = _dump(f"{path.as_uri()}#cycle={replay.cycles}")
    assert console == [] and state["errors"] == []
    assert [p["agent"] for p in state["players"]] == [
        "home_0", "home_1", "home_2", "away_0", "away_1"
    ]
    assert [p["number"] for p in state["players"]] == [0, 1, 2, 0, 1]
    assert state["cycles"] == replay.cycles < 150  # the early end is the last frame
    assert "3 v 2" in dom

"""Rendering: rgb_array frames from the Rust rasterizer and the pygame human window."""

from __future__ import annotations

import importlib.util
import json
import sys

import numpy as np
import pytest
from pettingzoo.test import render_test

import sos_soccer_env
from sos_soccer_env import SoccerTeamEnv, _core
from sos_soccer_env.envs.render import DEFAULT_SIZE, render_frame

HOME_COLOR = (220, 50, 47)
AWAY_COLOR = (38, 110, 220)


@pytest.fixture
def headless_pygame(monkeypatch):
    pytest.importorskip("pygame", reason="render_mode='human' needs pygame (the test extra has it)")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")


def _to_pixel(x: float, y: float, config: dict, size=DEFAULT_SIZE) -> tuple[int, int]:
    """World metres to the pixel the rasterizer puts them on (same fit as render.rs)."""
    f = config["field"]
    w, h = size
    scale = min(
        w / (f["length"] + 2 * f["player_margin"]), h / (f["width"] + 2 * f["player_margin"])
    )
    return int(w / 2 + x * scale), int(h / 2 - y * scale)


def _count(frame: np.ndarray, color) -> int:
    return int(np.all(frame == np.array(color, dtype=np.uint8), axis=2).sum())


def test_rgb_array_frames_of_the_parallel_env_show_the_game():
    env = sos_soccer_env.parallel_env(render_mode="rgb_array")
    env.reset(seed=3)
    first = env.render()
    assert isinstance(first, np.ndarray) and first.dtype == np.uint8
    assert first.shape == (DEFAULT_SIZE[1], DEFAULT_SIZE[0], 3)
    # Both teams are on the pitch in their colours, about equally.
    home, away = _count(first, HOME_COLOR), _count(first, AWAY_COLOR)
    assert home > 300 and away > 300 and 0.8 < home / away < 1.25
    chase = sos_soccer_env.make_bot("chase")
    obs, _ = env.reset(seed=3)
    for _ in range(40):
        acts = {a: np.zeros(4, np.float32) for a in env.agents}
        home = chase.act(np.stack([obs[f"home_{i}"] for i in range(11)]))
        acts.update({f"home_{i}": home[i] for i in range(11)})
        obs, *_ = env.step(acts)
    later = env.render()
    assert not np.array_equal(first, later)
    # The ball is drawn where the simulator has it.
    state = env.physical_state()
    bx, by = _to_pixel(state["ball"]["pos"][0], state["ball"]["pos"][1], env.config)
    assert tuple(later[by, bx]) == (255, 255, 255)
    env.close()


def test_frame_follows_players_and_ball():
    env = sos_soccer_env.parallel_env(render_mode="rgb_array", players_per_team=2)
    env.reset(seed=1)
    for _ in range(15):
        env.step({a: np.array([100.0, 0.0, 100.0, 0.0], np.float32) for a in env.agents})
    frame = env.render()
    state = env.physical_state()
    for i, p in enumerate(state["players"]):
        x, y = _to_pixel(p["pos"][0], p["pos"][1], env.config)
        # A few pixels off centre, clear of the number and the heading tick.
        patch = frame[y + 2 : y + 5, x - 4 : x - 1].reshape(-1, 3)
        want = HOME_COLOR if i < 2 else AWAY_COLOR
        assert any(tuple(px) == want for px in patch), (i, p)


def test_render_size_can_be_changed_and_is_checked():
    env = sos_soccer_env.parallel_env(render_mode="rgb_array")
    env.reset(seed=0)
    env.render_size = (320, 220)
    assert env.render().shape == (220, 320, 3)
    env.render_size = (4, 4)
    with pytest.raises(ValueError, match="16..=8192"):
        env.render()
    env.render_size = "big"
    with pytest.raises(ValueError, match="width, height"):
        env.render()


def test_no_render_mode_renders_nothing_and_bad_modes_are_named():
    env = sos_soccer_env.parallel_env()
    env.reset(seed=0)
    assert env.render() is None
    with pytest.raises(
        ValueError,
        match=r"render_mode 'ansi' is not supported; allowed: None, 'human', 'rgb_array'",
    ):
        sos_soccer_env.parallel_env(render_mode="ansi")
    with pytest.raises(ValueError, match="render_mode 'video' is not supported"):
        SoccerTeamEnv(render_mode="video")


def test_team_env_rgb_array():
    env = SoccerTeamEnv(opponent="chase", render_mode="rgb_array", max_cycles=20)
    obs, _ = env.reset(seed=5)
    frame = env.render()
    assert frame.shape == (440, 640, 3) and frame.dtype == np.uint8
    for _ in range(5):
        env.step(env.action_space.sample())
    assert not np.array_equal(frame, env.render())


def test_render_rgb_of_a_batch_and_its_errors():
    batch = _core.Batch("{}", [1, 2])
    a, b = render_frame(batch, 0), render_frame(batch, 1, size=(200, 150))
    assert a.shape == (440, 640, 3) and b.shape == (150, 200, 3)
    with pytest.raises(ValueError, match="match index 5 out of range"):
        render_frame(batch, 5)
    with pytest.raises(ValueError, match="each side must be in 16..=8192"):
        _core.render_rgb(batch, 0, 10, 10)


def test_pettingzoo_render_test_on_the_aec_view(headless_pygame):
    render_test(lambda render_mode=None: sos_soccer_env.env(render_mode=render_mode, max_cycles=30))


def test_pettingzoo_render_test_on_the_parallel_env_as_aec(headless_pygame):
    from pettingzoo.utils import parallel_to_aec

    render_test(
        lambda render_mode=None: parallel_to_aec(
            sos_soccer_env.parallel_env(render_mode=render_mode, players_per_team=3, cycle_ms=10)
        )
    )


def test_human_mode_opens_a_window_and_closes_it(headless_pygame):
    import pygame

    env = SoccerTeamEnv(render_mode="human", max_cycles=5, cycle_ms=1)
    env.reset(seed=0)
    assert pygame.display.get_surface().get_size() == DEFAULT_SIZE
    for _ in range(3):
        env.step(env.action_space.sample())
    assert env.render() is None
    env.close()
    assert not pygame.display.get_init()


def test_human_mode_without_pygame_says_what_to_install(monkeypatch):
    from gymnasium.error import DependencyNotInstalled

    monkeypatch.setitem(sys.modules, "pygame", None)  # makes `import pygame` fail
    # As Gymnasium's own envs: the env is made, render() (here called by reset) raises.
    env = sos_soccer_env.parallel_env(render_mode="human")
    assert env.metadata["render_modes"] == ["rgb_array"], "only what works is listed"
    hint = r"pip install '\.\[human\]' in the sos-soccer checkout"
    with pytest.raises(DependencyNotInstalled, match=hint):
        env.reset(seed=0)
    team = SoccerTeamEnv(render_mode="human")
    with pytest.raises(DependencyNotInstalled, match="rgb_array"):
        team.reset(seed=0)


def test_checkers_pass_on_an_install_without_pygame(monkeypatch):
    # Gymnasium's check_env and PettingZoo's render_test try every listed render mode.
    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env

    monkeypatch.setitem(sys.modules, "pygame", None)
    check_env(gym.make(sos_soccer_env.GYMNASIUM_ID, max_cycles=30).unwrapped)
    render_test(lambda render_mode=None: sos_soccer_env.env(render_mode=render_mode))
    # With pygame (where installed), "human" is listed again.
    monkeypatch.delitem(sys.modules, "pygame")
    if importlib.util.find_spec("pygame") is not None:
        assert "human" in sos_soccer_env.parallel_env().metadata["render_modes"]


# -- training plots (sos_soccer_env.media.plots): pictures of a run --------------------------


def _fake_run(tmp_path, generations=40):
    """A run directory in the trainer's formats (log.jsonl lines, tournament.json)."""
    run = tmp_path / "run"
    run.mkdir()
    lines = []
    for g in range(generations):
        counts = {
            "coverage": 1500 + 10 * g,
            "near_ball": 20 + g,
            "kicks": g,
            "counted_kicks": min(g, 50),
            "counted_out_kicks": 0,
            "out_kicks": 0,
            "ball_towards_goal": 60 + g,
            "goals": g // 10,
        }
        lines.append(
            {
                "generation": g,
                "games": 50,
                "games_total": 50 * (g + 1),
                "round_robin_games_total": 190 * (g + 1),
                "saving": 1 - 50 / 190,
                "champion": {"games": 5, "wins": 4, "draws": 1, "losses": 0, "counts": counts},
            }
        )
    text = "\n".join(json.dumps(x) for x in lines) + '\n{"generation": 40, "gam'  # still writing
    (run / "log.jsonl").write_text(text)
    standings = [
        {"rank": k + 1, "generation": g, "wins": 2 * k, "draws": 1, "losses": 8 - 2 * k}
        for k, g in enumerate((0, 10, 20, 30))
    ]
    (run / "tournament.json").write_text(json.dumps({"games": 12, "standings": standings}))
    return run


def _png(path):
    from PIL import Image

    img = np.asarray(Image.open(path).convert("RGB"))
    assert img.shape[0] > 300 and img.shape[1] > 500
    assert img.std() > 10, f"{path} is nearly blank"
    return img


def test_plots_of_a_run(tmp_path, capsys):
    pytest.importorskip("matplotlib", reason="training plots need matplotlib")
    from sos_soccer_env.media import plots

    run = _fake_run(tmp_path)
    assert len(plots.read_log(run)) == 40  # the cut-short last line is left out
    assert plots.population_of(plots.read_log(run)) == 20
    assert plots.main([str(run), "--out", str(tmp_path / "png")]) == 0
    for name in ("tournament", "guidelines", "games"):
        _png(tmp_path / "png" / f"{name}.png")
    assert "wrote" in capsys.readouterr().out


def test_plots_skip_what_is_missing_and_name_bad_lines(tmp_path, capsys):
    pytest.importorskip("matplotlib", reason="training plots need matplotlib")
    from sos_soccer_env.media import plots

    run = _fake_run(tmp_path)
    (run / "tournament.json").unlink()
    done = plots.plot_run(run, tmp_path / "out")
    assert "sos-evolve tournament" in done["tournament"]
    assert isinstance(done["guidelines"], type(tmp_path)) and isinstance(
        done["games"], type(tmp_path)
    )
    lines = (run / "log.jsonl").read_text().splitlines()
    lines[3] = "{oops"
    (run / "log.jsonl").write_text("\n".join(lines))
    with pytest.raises(ValueError, match=r"log.jsonl line 4 is not JSON"):
        plots.read_log(run)
    with pytest.raises(ValueError, match="no `standings`"):
        plots.plot_tournament({"games": 3}, tmp_path / "t.png")
    assert plots.main([str(tmp_path / "nowhere")]) == 2
    assert "not a directory" in capsys.readouterr().err


def test_figure5_formulas_are_the_spec():
    from sos_soccer_env.media import plots

    assert plots.swiss_games(20) == 50 and plots.swiss_games(50) == 150
    assert plots.round_robin_games(20) == 190 and plots.round_robin_games(50) == 1225
    assert plots.swiss_games(21) == 5 * 10  # odd: one bye a round

"""Replays: recording wrappers, bit-for-bit verification, damaged files, video export."""

from __future__ import annotations

import base64
import gzip
import json
from pathlib import Path

import numpy as np
import pytest

import sos_soccer_env
from sos_soccer_env import SoccerTeamEnv
from sos_soccer_env.media.replay import (
    FORMAT,
    RecordReplay,
    RecordTeamReplay,
    Replay,
    load,
    main,
    record_game,
)
from sos_soccer_env.media.replay import save_video as save_replay_video
from sos_soccer_env.media.video import save_video


def _play(env, bot_home, bot_away, seed):
    """Plays a whole game; returns the physical state and score after every cycle."""
    obs, _ = env.reset(seed=seed)
    n = env.players_per_team if hasattr(env, "players_per_team") else 11
    seen = [env.unwrapped.physical_state() if hasattr(env, "unwrapped") else None]
    infos = {}
    while env.agents:
        acts = {}
        for side, bot in (("home", bot_home), ("away", bot_away)):
            names = [f"{side}_{i}" for i in range(n)]
            acts.update(zip(names, bot.act(np.stack([obs[a] for a in names]))))
        obs, _, _, _, infos = env.step(acts)
        seen.append(env.unwrapped.physical_state())
    return seen, infos


@pytest.fixture(scope="module")
def game(tmp_path_factory):
    """A full default game, chase v random, recorded through the wrapper."""
    path = tmp_path_factory.mktemp("replay") / "game.replay.json.gz"
    inner = sos_soccer_env.parallel_env()
    env = RecordReplay(inner, path, meta={"home": "chase", "away": "random"})
    random = sos_soccer_env.make_bot("random")
    random.reset(seed=11)
    states, infos = _play(env, sos_soccer_env.make_bot("chase"), random, seed=3)
    return path, states, infos, env


def test_the_wrapper_writes_a_replay_at_the_final_whistle(game):
    path, states, infos, env = game
    assert env.saved == [path] and path.exists()
    with gzip.open(path, "rt") as f:
        raw = json.load(f)
    assert raw["format"] == FORMAT == "sos-soccer-replay" and raw["version"] == 2
    r = load(path)
    assert r.cycles == 300 and r.num_frames == 301
    assert r.meta["home"] == "chase" and r.meta["away"] == "random"
    assert r.config == env.unwrapped.config
    assert r.seed == env.unwrapped.seed_used
    final = env.unwrapped.result()
    assert r.result["score"] == [final["score"]["home"], final["score"]["away"]]
    assert r.result["score"] == list(infos["home_0"]["score"])
    assert list(r.score[-1]) == r.result["score"]
    assert r.result["counts"][0] == final["guidelines"]["home"]
    assert any(e["kind"] == "kick" for e in r.events)


def test_frames_are_the_game_to_a_centimetre(game):
    path, states, _, _ = game
    r = load(path)
    assert len(states) == r.num_frames
    for c in (0, 1, 77, 150, 300):
        s = states[c]
        want = np.array([[*p["pos"], p["dir"]] for p in s["players"]], dtype=np.float32)
        np.testing.assert_allclose(r.players[c][:, :2], want[:, :2], atol=0.0051)
        # Headings to 0.05 degrees (modulo the wrap at +-180).
        d = (r.players[c][:, 2] - want[:, 2] + 180) % 360 - 180
        assert np.abs(d).max() <= 0.051
        np.testing.assert_allclose(r.ball[c], s["ball"]["pos"], atol=0.0051)
        assert list(r.score[c]) == list(s["score"])


def test_a_recorded_game_reproduces_bit_for_bit(game):
    path, *_ = game
    report = load(path).verify()
    r = load(path)
    assert report == {"cycles": 300, "score": r.result["score"], "events": len(r.events)}
    assert r.actions.shape == (300, 22, 4) and r.actions.dtype == np.float32


def test_an_edited_file_fails_verification_at_the_edited_cycle(game, tmp_path):
    path, *_ = game
    raw = json.loads(gzip.open(path, "rt").read())
    acts = np.frombuffer(base64.b64decode(raw["actions"][99]), "<f4").copy()
    acts[0] = -acts[0] if acts[0] != 0 else 100.0  # home_0's dash at cycle 100
    raw["actions"][99] = base64.b64encode(acts.tobytes()).decode()
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(raw))
    with pytest.raises(ValueError, match=r"does not reproduce at cycle 100: .*home_0"):
        load(edited).verify()
    # An edited picture is caught too (no noise: the seed alone changes nothing here).
    raw = json.loads(gzip.open(path, "rt").read())
    raw["frames"]["ball"][50][0] += 1
    edited.write_text(json.dumps(raw))
    with pytest.raises(ValueError, match="does not reproduce at cycle 50: ball recorded"):
        load(edited).verify()


@pytest.mark.parametrize(
    "content, message",
    [
        (b"\x89PNG\r\n\x1a\n....", "not a sos-soccer replay"),
        (b'{"format": "something-else", "version": 1}', "foreign file"),
        (b'{"hello": 1}', "foreign file"),
        (b'{"format": "sos-soccer-replay", "version": 99}', "version 99 is not supported"),
        (b'{"format": "sos-soccer-replay", "version": 2}', "damaged replay"),
        (b'{"format": "sos-soccer-replay", "vers', "damaged replay: .*bad.replay: JSON"),
        (gzip.compress(b"{}", mtime=0)[:-6], "damaged replay: .*bad.replay: gzip data"),
    ],
)
def test_damaged_or_foreign_files_are_clear_errors(tmp_path, content, message):
    bad = tmp_path / "bad.replay"
    bad.write_bytes(content)
    with pytest.raises(ValueError, match=message):
        load(bad)


def test_inconsistent_contents_are_named(game, tmp_path):
    path, *_ = game
    raw = json.loads(gzip.open(path, "rt").read())
    raw["frames"]["players"][5] = raw["frames"]["players"][5][:-3]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(raw))
    with pytest.raises(ValueError, match=r"frames.players\[5\] has 63 values, expected 66"):
        load(bad)


def test_missing_file_is_an_os_error_naming_it(tmp_path):
    with pytest.raises(OSError, match="no-such.replay"):
        load(tmp_path / "no-such.replay")


def test_saving_into_a_missing_folder_fails_and_keeps_nothing(game, tmp_path):
    path, *_ = game
    with pytest.raises(OSError, match="cannot write"):
        load(path).save(tmp_path / "missing" / "x.json")
    assert not (tmp_path / "missing").exists()


def test_one_file_per_episode_and_a_cut_short_game_on_close(tmp_path):
    env = RecordReplay(sos_soccer_env.parallel_env(max_cycles=12), tmp_path / "ep{episode}.json")
    still = {a: np.zeros(4, np.float32) for a in env.possible_agents}
    for seed in (1, 2):
        env.reset(seed=seed)
        while env.agents:
            env.step(still)
    env.reset(seed=3)
    for _ in range(5):
        env.step(still)
    assert env.replay().cycles == 5
    env.close()
    names = [p.name for p in env.saved]
    assert names == ["ep0.json", "ep1.json", "ep2.json"]
    assert [load(p).cycles for p in env.saved] == [12, 12, 5]
    assert [load(p).seed for p in env.saved] == [1, 2, 3]
    for p in env.saved:
        load(p).verify()


def test_step_before_reset_is_a_clear_error(tmp_path):
    inner = sos_soccer_env.parallel_env(max_cycles=5)
    inner.reset(seed=0)
    env = RecordReplay(inner, tmp_path / "x.json")
    with pytest.raises(ValueError, match="call reset"):
        env.step({a: np.zeros(4, np.float32) for a in env.possible_agents})


def test_a_rejected_step_is_not_recorded(tmp_path):
    env = RecordReplay(sos_soccer_env.parallel_env(max_cycles=4), tmp_path / "x.json")
    env.reset(seed=0)
    ok = {a: np.zeros(4, np.float32) for a in env.possible_agents}
    env.step(ok)
    with pytest.raises(ValueError, match="finite"):
        env.step({**ok, "home_3": np.array([np.nan, 0, 0, 0], np.float32)})
    while env.agents:
        env.step(ok)
    r = load(env.saved[-1])
    assert r.cycles == 4
    r.verify()


def test_team_env_games_record_both_teams(tmp_path):
    env = RecordTeamReplay(
        SoccerTeamEnv(opponent="chase", team="away", max_cycles=60, normalize=True),
        tmp_path / "team.json.gz",
    )
    env.reset(seed=4)
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        done = term or trunc
    r = load(tmp_path / "team.json.gz")
    assert r.cycles == 60 and r.config["normalize"] is True
    assert r.verify()["cycles"] == 60
    # The opponent's (home) actions are in the file too: chase dashes.
    assert np.abs(r.actions[:, :11, 0]).max() > 0


def test_record_game_and_frames_render(tmp_path):
    r = record_game(tmp_path / "g.json", home="chase", away="chase", seed=2, max_cycles=40)
    assert isinstance(r, Replay) and r.cycles == 40
    a, b = r.render(0), r.render(40, width=320, height=220)
    assert a.shape == (440, 640, 3) and b.shape == (220, 320, 3)
    assert not np.array_equal(a, r.render(40))
    with pytest.raises(ValueError, match="out of range"):
        r.render(41)
    frames = list(r.iter_frames(64, 44, every=15))
    assert len(frames) == 4  # cycles 0, 15, 30 and the last, 40


def test_replay_files_are_compact(tmp_path):
    r = record_game(tmp_path / "g.json.gz", home="chase", away="random", seed=1)
    size = (tmp_path / "g.json.gz").stat().st_size
    # 300 cycles x 22 players: positions, headings, exact actions, hashes, events.
    assert size < 200_000, size
    r.save(tmp_path / "g.json")
    assert (tmp_path / "g.json").stat().st_size > size


def test_gif_and_mp4_export(tmp_path):
    pil = pytest.importorskip("PIL.Image", reason="GIF export needs Pillow")
    r = record_game(tmp_path / "g.json", seed=5, max_cycles=20)
    gif = save_video(r, tmp_path / "g.gif", width=160, height=110)
    with pil.open(gif) as im:
        assert im.size == (160, 110) and im.n_frames == 21
        assert im.info["duration"] == 200  # real time: 200 ms a cycle
    # A live rollout: frames from env.render().
    env = sos_soccer_env.parallel_env(render_mode="rgb_array", max_cycles=10)
    env.reset(seed=0)
    frames = [env.render()]
    while env.agents:
        env.step({a: env.action_space(a).sample() for a in env.agents})
        frames.append(env.render())
    save_video(frames, tmp_path / "live.gif", fps=10)
    with pil.open(tmp_path / "live.gif") as im:
        assert im.n_frames == 11 and im.info["duration"] == 100
    pytest.importorskip("imageio_ffmpeg", reason="MP4 export needs imageio-ffmpeg")
    mp4 = save_replay_video(tmp_path / "g.json", tmp_path / "g.mp4", every=2)
    assert mp4.stat().st_size > 1000
    import imageio.v2 as imageio

    with imageio.get_reader(str(mp4)) as reader:
        assert sum(1 for _ in reader) == 11  # cycles 0, 2, ..., 20


def test_video_errors_are_clear(tmp_path):
    with pytest.raises(ValueError, match="video format"):
        save_video([], tmp_path / "x.bmp")
    with pytest.raises(ValueError, match="RGB uint8"):
        save_video([np.zeros((4, 4), np.float32)], tmp_path / "x.gif")
    with pytest.raises(ValueError, match="no frames"):
        save_video([], tmp_path / "x.gif")
    assert not list(tmp_path.iterdir()), "nothing half-written is left behind"


def test_command_line(tmp_path, capsys):
    out = tmp_path / "cli.json.gz"
    assert (
        main(["record", str(out), "--home", "chase", "--away", "still", "--max-cycles", "30"]) == 0
    )
    assert main(["verify", str(out)]) == 0
    assert "reproduces bit for bit" in capsys.readouterr().out
    assert main(["html", str(out), str(tmp_path / "v.html")]) == 0
    assert (tmp_path / "v.html").read_text().startswith("<!DOCTYPE html>")
    (tmp_path / "junk").write_text("junk")
    assert main(["verify", str(tmp_path / "junk")]) == 2
    assert "not a sos-soccer replay" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["ga-chase", "ippo"])
def test_replays_recorded_with_the_c_librarys_trigonometry_still_reproduce(name):
    # Recorded on 2026-12-16 (the evolved-against-RL study's replays, noise on), when the
    # sensors and the physics took atan2f and sincosf from glibc 2.36; the simulator's
    # own ports of them (issue 19) must replay every cycle bit for bit.
    path = Path(__file__).parent / "data" / "replays-glibc-2.36" / f"{name}.json.gz"
    report = load(path, verify=False).verify()
    assert report["cycles"] == 300
    assert report["score"] == {"ga-chase": [2, 0], "ippo": [0, 3]}[name]

"""Command lines and in-process use under misuse (issue 15): one-line errors with exit
code 2 instead of tracebacks, replays that fail verification refused everywhere, and a
host process whose Ctrl-C handling survives ``cli.main(["train", ...])``."""

from __future__ import annotations

import gzip
import json
import os
import subprocess
import sys
import textwrap

import pytest

from sos_soccer_env.media.replay import Replay, load, main, record_game

ENV = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}


def run(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, *args], capture_output=True, text=True, timeout=timeout, env=ENV
    )


def assert_one_line_error(proc: subprocess.CompletedProcess, *words: str) -> None:
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 or proc.stderr.startswith("usage:"), proc.stderr
    for w in words:
        assert w in proc.stderr, proc.stderr


# -- item 7: errors, not tracebacks --------------------------------------------------------


def test_league_into_an_unwritable_out_is_a_one_line_error(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    proc = run(
        "-m", "sos_soccer_env.study.league", "chase", "still", "--seeds", "1",
        "--max-cycles", "20", "--bootstrap", "10", "--no-plot", "--out", str(blocker / "x"),
    )  # fmt: skip
    assert_one_line_error(proc, "sos-league: cannot write", str(blocker / "x"))


@pytest.fixture(scope="module")
def replay_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("replays") / "game.json.gz"
    record_game(path, "chase", "random", seed=2, max_cycles=30, players_per_team=2)
    return path


@pytest.mark.parametrize("every", ["0", "-3", "x"])
def test_video_every_below_one_is_a_usage_error(replay_file, tmp_path, every):
    out = tmp_path / "v.gif"
    proc = run(
        "-m", "sos_soccer_env.media.replay", "video", str(replay_file), str(out),
        "--every", every,
    )  # fmt: skip
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert "--every: expected an integer >= 1" in proc.stderr
    assert not out.exists()


def test_save_video_every_zero_is_a_value_error(replay_file, tmp_path):
    for every in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="every must be an integer >= 1"):
            load(replay_file).save_video(tmp_path / "v.gif", every=every)


# -- item 3: loading a replay re-simulates it ----------------------------------------------


def tampered(replay_file, tmp_path, edit) -> os.PathLike:
    raw = json.loads(gzip.open(replay_file, "rt").read())
    edit(raw)
    out = tmp_path / "tampered.json"
    out.write_text(json.dumps(raw))
    return out


EDITS = {
    # Fields the reader takes as they are; only the re-simulation shows they are false.
    "result.fitness": lambda r: r["result"]["fitness"].__setitem__(0, 1e9),
    "goal_weight": lambda r: r["config"]["fitness"].__setitem__("goal_weight", 1.0),
    "ball frame": lambda r: r["frames"]["ball"][10].__setitem__(0, r["frames"]["ball"][10][0] + 7),
}


@pytest.mark.parametrize("field", EDITS)
def test_load_refuses_a_replay_that_fails_verification(replay_file, tmp_path, field):
    path = tampered(replay_file, tmp_path, EDITS[field])
    # Readable as a file, so only the re-simulation can tell.
    assert Replay.load(path, verify=False).cycles == 30
    with pytest.raises(ValueError, match="reproduce"):
        load(path)
    with pytest.raises(ValueError, match="reproduce"):
        Replay.from_bytes(path.read_bytes())


@pytest.mark.parametrize("command", ["html", "video", "info"])
def test_commands_refuse_a_replay_that_fails_verification(replay_file, tmp_path, capsys, command):
    path = tampered(replay_file, tmp_path, EDITS["result.fitness"])
    args = [command, str(path)] + ([] if command == "info" else [str(tmp_path / f"out.{command}")])
    if command == "video":
        args[-1] = str(tmp_path / "out.gif")
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "reproduce" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tampered.json"]


def test_an_untouched_replay_still_loads_and_views(replay_file, tmp_path):
    assert load(replay_file).cycles == 30
    assert main(["html", str(replay_file), str(tmp_path / "v.html")]) == 0


# -- item 6: the host's Ctrl-C after an in-process train -----------------------------------

SIGINT_SCRIPT = textwrap.dedent(
    """
    import os, signal, sys, threading, time
    from sos_soccer_env import cli

    def train(out, generations):
        return cli.main(["train", "--population", "4", "--generations", str(generations),
                         "--hidden", "1", "--out", out, "-q", "--force"])

    def ctrl_c_is_keyboard_interrupt(label):
        # A process-directed SIGINT may land on one of the trainer's threads; Python's
        # handler then runs at the main thread's next bytecode, so wait in short naps.
        try:
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(200):
                time.sleep(0.05)
        except KeyboardInterrupt:
            return
        blocked = signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, [])
        print(f"{label}: SIGINT did not raise KeyboardInterrupt (handler "
              f"{signal.getsignal(signal.SIGINT)!r}, blocked {blocked})", flush=True)
        sys.exit(3)

    # The host starts with Python's own Ctrl-C handling, whatever the process that
    # started it left blocked or ignored (a child inherits both).
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    signal.signal(signal.SIGINT, signal.default_int_handler)
    before = signal.getsignal(signal.SIGINT)
    assert train(sys.argv[1] + "/a", 2) == 0
    assert signal.getsignal(signal.SIGINT) is before
    ctrl_c_is_keyboard_interrupt("after train")
    ctrl_c_is_keyboard_interrupt("twice")  # no exit(130) from a left-over handler
    # A later train in the same process still stops cleanly on Ctrl-C ...
    threading.Timer(1.5, os.kill, (os.getpid(), signal.SIGINT)).start()
    code = train(sys.argv[1] + "/b", 10**6)
    assert code == 130, code
    # ... and hands Ctrl-C back again.
    ctrl_c_is_keyboard_interrupt("after the interrupted train")
    print("ok", flush=True)
    """
)


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_train_in_process_gives_the_host_its_ctrl_c_back(tmp_path):
    script = tmp_path / "host.py"
    script.write_text(SIGINT_SCRIPT)
    proc = run(str(script), str(tmp_path), timeout=300)
    assert proc.returncode == 0 and proc.stdout.strip().endswith("ok"), (
        proc.returncode,
        proc.stdout,
        proc.stderr[-2000:],
    )
    assert "interrupted: stopping the games" in proc.stderr


SIGTERM_SCRIPT = textwrap.dedent(
    """
    import os, signal, sys, threading
    from sos_soccer_env import cli

    def train(out, generations):
        return cli.main(["train", "--population", "4", "--generations", str(generations),
                         "--hidden", "1", "--out", out, "-q", "--force"])

    # SIGTERM during train: a checkpoint, then 143; twice in one process.
    for name in ("a", "b"):
        threading.Timer(1.5, os.kill, (os.getpid(), signal.SIGTERM)).start()
        code = train(sys.argv[1] + "/" + name, 10**6)
        assert code == 143, code
        assert os.path.exists(sys.argv[1] + "/" + name + "/checkpoint.json")
    print("trained", flush=True)
    # The host's SIGTERM is back: the default, which ends the process at once.
    os.kill(os.getpid(), signal.SIGTERM)
    signal.pthread_kill(threading.get_ident(), 0)
    print("SIGTERM after train did not end the process", flush=True)
    """
)


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_train_in_process_stops_on_sigterm_and_gives_the_host_its_sigterm_back(tmp_path):
    script = tmp_path / "host.py"
    script.write_text(SIGTERM_SCRIPT)
    proc = run(str(script), str(tmp_path), timeout=300)
    assert proc.returncode == -15 and proc.stdout.strip().endswith("trained"), (
        proc.returncode,
        proc.stdout,
        proc.stderr[-2000:],
    )
    assert proc.stderr.count("terminated (SIGTERM)") == 2, proc.stderr[-2000:]

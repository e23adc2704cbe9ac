"""The console scripts at their edges (issue 39, items 8-10): Ctrl-C while a command
starts, a missing team file, a missing dependency. Each is one line and an exit code
(130 interrupted, 2 refused), never a traceback, and a refused command writes nothing.

The commands run as the real console scripts (``.venv/bin/sos-evolve``, ...) or as
``python -m``, in subprocesses: what is tested is what a user's terminal shows.
"""

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from sos_soccer_env import console

BIN = Path(sys.executable).parent


def script(name: str) -> str:
    path = BIN / name
    if not path.exists():
        pytest.skip(f"{path} is not installed (pip install -e . puts it there)")
    return str(path)


def with_path(folder: Path) -> str:
    """PYTHONPATH with ``folder`` first (its sitecustomize.py runs at start-up)."""
    return os.pathsep.join(filter(None, [str(folder), os.environ.get("PYTHONPATH")]))


def one_line(text: str) -> str:
    lines = [line for line in text.splitlines() if line.strip()]
    assert len(lines) == 1, text
    assert "Traceback" not in text
    return lines[0]


# -- Ctrl-C while a command starts (item 8) -----------------------------------------------

#: Raises SIGINT in the process itself just as it imports the module named by
#: SOS_TEST_SIGINT_AT: a Ctrl-C at exactly that moment of the start-up.
SITECUSTOMIZE = """
import os, signal, sys

class _SigintAt:
    def find_spec(self, name, path=None, target=None):
        if name == os.environ.get("SOS_TEST_SIGINT_AT"):
            sys.meta_path.remove(self)
            signal.raise_signal(signal.SIGINT)
        return None

if os.environ.get("SOS_TEST_SIGINT_AT"):
    sys.meta_path.insert(0, _SigintAt())
"""


@pytest.mark.parametrize(
    "command, argv, module",
    [
        ("sos-evolve", ["train", "--population", "4"], "gymnasium"),
        ("sos-evolve", ["train", "--population", "4"], "pettingzoo"),
        ("sos-evolve", ["train", "--population", "4"], "sos_soccer_env._core"),
        ("sos-evolve", ["train", "--population", "4"], "sos_soccer_env.cli"),
        ("sos-baselines", ["train"], "sos_soccer_env.rl.resume"),
        ("sos-baselines", ["train"], "torch"),  # inside main: the dependency check
        ("sos-league", ["still", "chase"], "sos_soccer_env.study.league"),
        ("sos-study", ["--help"], "sos_soccer_env.study.evolved_vs_rl"),
    ],
)
def test_ctrl_c_at_each_import_of_the_start_up_is_one_line_and_130(tmp_path, command, argv,
                                                                    module):  # fmt: skip
    (tmp_path / "sitecustomize.py").write_text(SITECUSTOMIZE)
    env = os.environ | {"PYTHONPATH": with_path(tmp_path), "SOS_TEST_SIGINT_AT": module}
    out = tmp_path / "out"
    done = subprocess.run([script(command), *argv, "--out", str(out)] if command != "sos-study"
                          else [script(command), *argv],
                          env=env, capture_output=True, text=True, timeout=120)  # fmt: skip
    assert done.returncode == 130, (done.returncode, done.stderr)
    line = one_line(done.stderr)
    assert line.startswith(f"{command}: interrupted"), line
    assert not out.exists()


def _wait_for_numpy(pid: int) -> None:
    """Until the process has numpy loaded (its import of the package has begun, so the
    interpreter's own start-up is over), or has ended."""
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        try:
            if "_multiarray_umath" in Path(f"/proc/{pid}/maps").read_text():
                return
        except (FileNotFoundError, ProcessLookupError):
            return
        time.sleep(0.001)


@pytest.mark.skipif(not Path("/proc/self/maps").exists(), reason="reads /proc/PID/maps")
def test_ctrl_c_at_any_early_instant_of_sos_evolve_train_is_never_a_traceback(tmp_path):
    """The issue's reproduction: SIGINT at instants through the first second of
    ``sos-evolve train`` (here 0.1-0.2 s of interpreter start-up, then about 0.5 s of
    imports and checks before the trainer runs). Each instant is counted from the
    moment numpy is loaded: before the package's first line runs, a Ctrl-C belongs to
    the interpreter's own start-up (its site import; RELIABILITY.md, RL runs), which
    no code of the package can reach. Each one is exit 130 with one line (or the
    trainer's own "interrupted: ..." once it runs, then its checkpoint), never a
    traceback."""
    command = [script("sos-evolve"), "train", "--population", "4", "--hidden", "0",
               "--generations", "100000", "-q"]  # fmt: skip
    lines = []
    # The last instant (None): once the trainer has logged a generation, so that it
    # runs with its own handler however loaded the machine is.
    for k, delay in enumerate((0.0, 0.03, 0.08, 0.15, 0.25, 0.35, 0.5, 0.7, 1.0, None)):
        out = tmp_path / f"run{k}"
        process = subprocess.Popen([*command, "--out", str(out)], stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True)  # fmt: skip
        _wait_for_numpy(process.pid)
        if delay is None:
            deadline = time.monotonic() + 60
            while not (out / "log.jsonl").exists() and time.monotonic() < deadline:
                time.sleep(0.01)
        else:
            time.sleep(delay)
        process.send_signal(signal.SIGINT)
        try:
            stdout, stderr = process.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            process.kill()
            stdout, stderr = process.communicate()
            pytest.fail(f"SIGINT at {delay} s did not stop sos-evolve train: {stderr}")
        assert "Traceback" not in stdout + stderr, (delay, stdout + stderr)
        assert process.returncode == 130, (delay, process.returncode, stdout + stderr)
        lines.append(stderr.strip().splitlines()[-1])
    # Both sides of the hand-over were hit: the start-up's line, then the trainer's.
    assert "sos-evolve: interrupted while starting; nothing was done" in lines, lines
    assert any(line.startswith("interrupted: stopping the games") for line in lines)


def test_the_guard_is_only_for_the_commands_processes():
    assert console.started_as("/x/.venv/bin/sos-league", []) == "sos-league"
    assert console.started_as("-m", ["python", "-m", "sos_soccer_env.cli", "train"]) == (
        "sos-evolve"
    )
    assert console.started_as("-m", ["python", "-m", "sos_soccer_env.rl.baselines"]) == (
        "sos-baselines"
    )
    assert console.started_as("/usr/bin/pytest", ["pytest", "-q"]) is None
    assert console.started_as("myscript.py", ["python", "myscript.py", "-m", "x"]) is None
    # A program that imports the package keeps Python's Ctrl-C (KeyboardInterrupt).
    code = "import signal, sos_soccer_env; print(signal.getsignal(signal.SIGINT).__name__)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)  # fmt: skip
    assert done.stdout.strip() == "default_int_handler", done.stderr


def test_a_command_gets_pythons_ctrl_c_back_once_its_main_runs(tmp_path):
    """Inside ``main`` a Ctrl-C is a KeyboardInterrupt again (the commands handle it:
    a checkpoint, a resume hint), and one they do not handle is one line and 130."""
    code = textwrap.dedent(
        """
        import signal, sys
        sys.argv[0] = "sos-league"
        from sos_soccer_env import console
        console.guard_startup()
        assert signal.getsignal(signal.SIGINT) is not signal.default_int_handler

        @console.command("sos-league")
        def main(argv=None):
            assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
            signal.raise_signal(signal.SIGINT)
            return 0

        sys.exit(main())
        """
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)  # fmt: skip
    assert done.returncode == 130, done.stderr
    assert one_line(done.stderr) == "sos-league: interrupted"


# -- a missing team file (item 9) ---------------------------------------------------------


def test_league_with_a_missing_genome_file_is_one_line_naming_it_and_the_team(tmp_path):
    missing = tmp_path / "missing.json"
    out = tmp_path / "league"
    done = subprocess.run([script("sos-league"), f"evolved:{missing}", "chase",
                           "--out", str(out)],
                          capture_output=True, text=True, timeout=120)  # fmt: skip
    assert done.returncode == 2, done.stderr
    line = one_line(done.stderr)
    assert f"team 'evolved:{missing}'" in line and str(missing) in line, line
    assert not out.exists()


def test_league_in_process_names_the_team_of_a_missing_file(tmp_path, capsys):
    from sos_soccer_env.study import league

    missing = tmp_path / "gone.json"
    assert league.main([f"evolved:{missing}", "chase", "--out", str(tmp_path / "o")]) == 2
    line = one_line(capsys.readouterr().err)
    assert line.startswith(f"sos-league: team 'evolved:{missing}': genome file {missing} does "
                           "not exist (a genome is a champion.json")  # fmt: skip


# -- a missing dependency (item 10 and every console script) ------------------------------

#: Runs a command's main with some modules blocked (sys.modules[name] = None makes
#: `import name` fail as if the package were not installed).
BLOCKED = """
import sys
for name in sys.argv[1].split(","):
    sys.modules[name] = None
import importlib
module, argv = sys.argv[2], sys.argv[3:]
sys.exit(importlib.import_module(module).main(argv))
"""


def run_blocked(blocked: str, module: str, argv: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", BLOCKED, blocked, module, *argv],
                          capture_output=True, text=True, timeout=180)  # fmt: skip


@pytest.mark.parametrize(
    "blocked, argv, named",
    [
        ("tensorboard", [], "tensorboard"),
        ("tqdm,rich", [], "tqdm, rich"),  # the progress bar's
        ("torchrl", ["--algo", "mappo"], "torchrl"),
        ("tensordict", ["--algo", "mappo"], "torchrl, tensordict"),  # torchrl needs it too
        ("stable_baselines3", [], "stable-baselines3"),
    ],
)
def test_train_without_a_package_of_the_rl_extra_is_one_line_with_the_fix(tmp_path, blocked,
                                                                          argv, named):  # fmt: skip
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("torchrl")
    out = tmp_path / "run"
    done = run_blocked(blocked, "sos_soccer_env.rl.baselines",
                       ["train", *argv, "--timesteps", "200", "--num-matches", "1",
                        "--n-steps", "8", "--batch-size", "88", "--max-cycles", "10",
                        "--eval-seeds", "1", "--out", str(out)])  # fmt: skip
    assert done.returncode == 2, done.stderr[-3000:]
    line = one_line(done.stderr)
    assert f"needs {named} of the 'rl' extra" in line, line
    assert "pip install '.[rl]' in the sos-soccer checkout" in line, line
    assert not out.exists()  # refused before anything is written


def test_the_progress_bars_packages_are_needed_only_with_the_progress_bar(tmp_path):
    pytest.importorskip("stable_baselines3")
    from sos_soccer_env.rl.train_options import rl_modules

    assert {"tqdm", "rich"} <= set(rl_modules(argparse_namespace(algo="ippo")))
    assert not {"tqdm", "rich"} & set(rl_modules(argparse_namespace(algo="ippo", no_progress=True)))
    assert {"torchrl", "tensordict"} <= set(rl_modules(argparse_namespace(algo="mappo")))


def argparse_namespace(**kwargs):
    import argparse

    return argparse.Namespace(**({"no_progress": False} | kwargs))


def test_restarts_and_league_name_a_missing_package_with_the_fix(tmp_path):
    pytest.importorskip("stable_baselines3")
    out = tmp_path / "restarts"
    done = run_blocked("tensorboard", "sos_soccer_env.rl.baselines",
                       ["restarts", "--attempts", "1", "--out", str(out)])  # fmt: skip
    assert done.returncode == 2, done.stderr[-3000:]
    line = one_line(done.stderr)
    assert "restarts --algo ippo needs tensorboard" in line and "pip install '.[rl]'" in line
    assert not out.exists()
    done = run_blocked("stable_baselines3", "sos_soccer_env.study.league",
                       [f"ppo:{tmp_path / 'model.zip'}", "chase", "--out", str(out)])  # fmt: skip
    assert done.returncode == 2, done.stderr[-3000:]
    line = one_line(done.stderr)
    assert "ppo: teams need stable-baselines3 of the 'rl' extra" in line, line
    assert not out.exists()


@pytest.mark.parametrize("command", ["sos-evolve", "sos-league"])
def test_a_missing_base_dependency_is_one_line_with_the_fix(tmp_path, command):
    """numpy, gymnasium, pettingzoo: the package's own dependencies, imported before
    any command's main."""
    (tmp_path / "sitecustomize.py").write_text("import sys\nsys.modules['pettingzoo'] = None\n")
    env = os.environ | {"PYTHONPATH": with_path(tmp_path)}
    done = subprocess.run([script(command), "--help"], env=env, capture_output=True, text=True,
                          timeout=120)  # fmt: skip
    assert done.returncode == 2, done.stderr
    line = one_line(done.stderr)
    assert line.startswith(f"{command}: cannot import pettingzoo") and "pip install ." in line


def test_a_study_with_rl_arms_names_a_missing_package_before_training(tmp_path):
    pytest.importorskip("stable_baselines3")
    out = tmp_path / "study"
    config = Path(__file__).resolve().parents[1] / "docs" / "evolved-vs-rl" / "study.toml"
    done = run_blocked("tensorboard", "sos_soccer_env.study.evolved_vs_rl",
                       [str(config), "--quick", "--out", str(out)])  # fmt: skip
    assert done.returncode == 2, done.stderr[-3000:]
    line = one_line(done.stderr)
    assert line == ("sos-study: an RL arm (sos-baselines train) needs tensorboard of the 'rl' "
                    "extra, not installed here: pip install '.[rl]' in the sos-soccer checkout")
    assert not out.exists()

"""The trainers that sos-study and sos-baselines restarts start import the installed
package, never a source folder ``sos_soccer_env/`` in the working directory.

After a plain install, the checkout's own ``sos_soccer_env/`` (without the compiled
``_core``) sat first on the children's ``sys.path`` when run from the repository root,
and every attempt failed with a circular-import error. A stand-in source folder that
cannot be imported plays that checkout here."""

from __future__ import annotations

import subprocess

import pytest

from sos_soccer_env.rl import restarts
from sos_soccer_env.study import evolved_vs_rl as study


@pytest.fixture
def shadowing_checkout(tmp_path, monkeypatch):
    """A working directory whose ``sos_soccer_env/`` fails to import."""
    source = tmp_path / "checkout" / "sos_soccer_env"
    source.mkdir(parents=True)
    (source / "__init__.py").write_text("raise ImportError('the source tree was imported')\n")
    monkeypatch.chdir(source.parent)
    return source.parent


def _help_of(command: list[str]) -> list[str]:
    """The command up to its subcommand, asking for its help instead of training."""
    return [*command[: command.index("train") + 1], "--help"]


def _run(command: list[str], cwd) -> subprocess.CompletedProcess:
    return subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=120)


def test_a_restarts_attempt_imports_the_installed_package(shadowing_checkout, tmp_path):
    command = restarts.attempt_command(tmp_path / "out", 0, 5, ["--algo", "ippo"])
    done = _run(_help_of(command), shadowing_checkout)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "--time-budget" in done.stdout


@pytest.mark.parametrize("trainer, flag", [("rl", "--time-budget"), ("evolve", "--generations")])
def test_a_study_run_imports_the_installed_package(shadowing_checkout, tmp_path, trainer, flag):
    config = dict(study.DEFAULTS, arms={"a": {"trainer": trainer, "args": []}})
    command = study.train_command(config, "a", 0, tmp_path / "out")
    done = _run(_help_of(command), shadowing_checkout)
    assert done.returncode == 0, done.stderr[-2000:]
    assert flag in done.stdout


@pytest.mark.parametrize("make", ["python_module_command", "runpy_module_command"])
def test_the_module_gets_its_arguments_and_the_log_shows_python_m(shadowing_checkout, make):
    from sos_soccer_env.rl import subprocesses
    from sos_soccer_env.rl.subprocesses import shown

    # runpy_module_command is what Python 3.9 and 3.10 run (no -P there).
    command = [*getattr(subprocesses, make)("sos_soccer_env.rl.baselines"), "train", "--help"]
    done = _run(command, shadowing_checkout)
    assert done.returncode == 0 and "--time-budget" in done.stdout, done.stderr[-2000:]
    assert shown(command).startswith("python ")
    assert shown(command).endswith(" -m sos_soccer_env.rl.baselines train --help")


def test_python_m_in_a_checkout_without_the_extension_says_why(tmp_path):
    """After a plain install, `python -m sos_soccer_env.cli` in the checkout imports its
    source folder (no compiled _core): one line that says so, not "reinstall"."""
    import sys
    from pathlib import Path

    import sos_soccer_env

    checkout = tmp_path / "checkout"
    (checkout / "sos_soccer_env").mkdir(parents=True)
    (checkout / "pyproject.toml").write_text("")
    installed = Path(sos_soccer_env.__file__).parent
    for name in ("__init__.py", "console.py"):
        (checkout / "sos_soccer_env" / name).write_text((installed / name).read_text())
    done = _run([sys.executable, "-m", "sos_soccer_env.cli", "games"], checkout)
    assert done.returncode == 2, done.stderr[-2000:]
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    assert lines[0].startswith("sos-evolve: python -m found the source tree first"), lines
    assert str(checkout) in lines[0] and "reinstall" not in lines[0], lines

"""The hints `sos-evolve` prints name the command as the user invoked it (issue 38 item 2):
a bare ``sos-evolve`` works only when PATH finds that very script."""

import os
import sys

from sos_soccer_env import cli


def test_the_trainer_s_hints_name_the_script_as_invoked(tmp_path, monkeypatch):
    script = tmp_path / "venv" / "bin" / "sos-evolve"
    script.parent.mkdir(parents=True)
    script.write_text("#!/bin/sh\n")
    script.chmod(0o755)
    # Not on PATH (a venv that is not activated): the path it was started by.
    monkeypatch.setattr(sys, "argv", [str(script), "train"])
    monkeypatch.setenv("PATH", os.defpath)
    assert cli.invoked_as() == str(script)
    # On PATH, that very script: its bare name.
    monkeypatch.setenv("PATH", f"{script.parent}{os.pathsep}{os.defpath}")
    assert cli.invoked_as() == "sos-evolve"
    # Another sos-evolve first on PATH: the path, which is the one that was run.
    other = tmp_path / "other" / "sos-evolve"
    other.parent.mkdir()
    other.write_text("#!/bin/sh\n")
    other.chmod(0o755)
    monkeypatch.setenv("PATH", f"{other.parent}{os.pathsep}{script.parent}")
    assert cli.invoked_as() == str(script)
    # python -m sos_soccer_env.cli: the same again.
    monkeypatch.setattr(sys, "argv", [cli.__file__, "train"])
    assert cli.invoked_as() == f"{sys.executable} -m sos_soccer_env.cli"

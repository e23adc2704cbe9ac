"""The ``sos-evolve`` command that ``pip install`` puts on PATH.

The whole command line is parsed and run in Rust (the same code as the
``sos-evolve`` binary of ``cargo install --path evolve``); what lives in
Python plugs in from the binding: ``plot`` and ``train --plot`` draw with
matplotlib (``sos_soccer_env.media.plots``), and ``train --executor ray
[--address ADDR] [--games-per-task N]`` plays every round on a Ray cluster
(``sos_soccer_env.cluster.ray_executor``), with the same results.

Ctrl-C before ``train`` has put its own handler in place (the imports, the
command line's checks) is one line and exit 130, never a traceback
(``sos_soccer_env.console``).
"""

from __future__ import annotations

import os
import shutil
import sys

from sos_soccer_env import _core, console


def invoked_as() -> str:
    """The command as the user typed it, for the hints the trainer prints: ``sos-evolve``
    when PATH finds this very script, else the script's path (``.venv/bin/sos-evolve`` when
    the venv is not activated), else ``python -m sos_soccer_env.cli``."""
    script = sys.argv[0] if sys.argv and sys.argv[0] else ""
    if os.path.basename(script) != "sos-evolve":
        return f"{sys.executable} -m sos_soccer_env.cli"
    found = shutil.which("sos-evolve")
    if found and os.path.realpath(found) == os.path.realpath(script):
        return "sos-evolve"
    return script


@console.command("sos-evolve")
def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    return _core.evolve_cli([invoked_as(), *map(str, args)])


if __name__ == "__main__":
    sys.exit(main())

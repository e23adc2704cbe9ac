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

import sys

from sos_soccer_env import _core, console


@console.command("sos-evolve")
def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    return _core.evolve_cli(["sos-evolve", *map(str, args)])


if __name__ == "__main__":
    sys.exit(main())

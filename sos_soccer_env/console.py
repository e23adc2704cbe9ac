"""What the console scripts share: Ctrl-C while one starts, and one line for what is missing.

A command spends its first few tenths of a second importing (numpy, gymnasium, the
binding; torch for the RL commands) before its ``main`` runs, and Python's own
Ctrl-C there is a KeyboardInterrupt traceback from deep inside an import.
``guard_startup`` (the first thing the package's ``__init__`` does) makes a Ctrl-C
in that time exit 130 with one line, and a missing base dependency one line and 2,
but only in a process that is one of the commands (``started_as``): a program that
imports the package keeps Python's behaviour. ``command`` wraps each command's
``main``: it puts Python's Ctrl-C back (the commands' own handling, such as a
checkpoint or a resume hint, works on it) and turns a KeyboardInterrupt that no
command caught into one line and 130.

No module of the package is imported here: this runs before any of them.
"""

from __future__ import annotations

import functools
import importlib
import os
import signal
import sys
import threading
from typing import Callable

#: The console scripts and the modules whose ``main`` they run (``python -m`` too).
COMMANDS = {
    "sos-evolve": "sos_soccer_env.cli",
    "sos-baselines": "sos_soccer_env.rl.baselines",
    "sos-league": "sos_soccer_env.study.league",
    "sos-study": "sos_soccer_env.study.evolved_vs_rl",
}
#: The exit code of an interrupted command (128 + SIGINT, as a shell reports it).
INTERRUPTED = 130
#: The exit code of a refused command: a bad option, a missing file or dependency.
REFUSED = 2


def install_hint(extra: str | None = None) -> str:
    """How to install the package (with ``extra``) from its checkout."""
    target = "." if extra is None else f"'.[{extra}]'"
    return f"pip install {target} in the sos-soccer checkout"


def started_as(argv0: str | None = None, orig_argv: list[str] | None = None) -> str | None:
    """The command this process was started as (``sos-league``, ...), or None."""
    argv0 = (sys.argv[0] if sys.argv else "") if argv0 is None else argv0
    name = os.path.basename(argv0)
    if name in COMMANDS:
        return name
    # `python -m sos_soccer_env.cli`: while the package imports, argv[0] is only "-m".
    orig = list(getattr(sys, "orig_argv", [])) if orig_argv is None else orig_argv
    modules = {module: command for command, module in COMMANDS.items()}
    for flag, module in zip(orig, orig[1:]):
        if flag == "-m" and module in modules:
            return modules[module]
    return None


def _interrupted_while_starting(signum, frame) -> None:
    # Only imports run before main: nothing is half written, so leave at once.
    name = started_as() or "sos-soccer"
    os.write(2, f"{name}: interrupted while starting; nothing was done\n".encode())
    os._exit(INTERRUPTED)


def guard_startup() -> None:
    """In a command's process: Ctrl-C exits 130 with one line until its ``main`` runs."""
    if started_as() is None or threading.current_thread() is not threading.main_thread():
        return
    if signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        return  # Ctrl-C is ignored or handled by someone else (nohup, an embedding host)
    signal.signal(signal.SIGINT, _interrupted_while_starting)


def end_startup_guard() -> None:
    """Python's Ctrl-C (KeyboardInterrupt) again, once a command's ``main`` runs."""
    if signal.getsignal(signal.SIGINT) is _interrupted_while_starting:
        signal.signal(signal.SIGINT, signal.default_int_handler)


def import_failed(err: ImportError) -> None:
    """A base dependency missing while a command starts: one line and exit 2 (in any
    other process the ImportError goes on to the importer)."""
    name = started_as()
    if name is None:
        return
    tree = unbuilt_source_tree(err)
    if tree is not None:
        # `python -m` in the checkout: its source folder shadows the installed package.
        print(f"{name}: python -m found the source tree first ({tree}, the working directory), "
              f"which has no compiled extension: run {name}, or python -m from another directory",
              file=sys.stderr)  # fmt: skip
        raise SystemExit(REFUSED)
    missing = err.name or str(err)
    print(f"{name}: cannot import {missing} ({err}); reinstall: {install_hint()}",
          file=sys.stderr)  # fmt: skip
    raise SystemExit(REFUSED)


def unbuilt_source_tree(err: ImportError) -> str | None:
    """The checkout whose ``sos_soccer_env/`` failed to import for want of ``_core``
    (never built there: a plain install builds it into site-packages), or None."""
    path = getattr(err, "path", None) or ""
    package = os.path.dirname(path)
    root = os.path.dirname(package)
    if os.path.basename(package) != "sos_soccer_env" or "_core" not in str(err):
        return None
    if not os.path.isfile(os.path.join(root, "pyproject.toml")):
        return None
    if any(f.startswith("_core.") for f in os.listdir(package)):
        return None
    return root or "."


def command(name: str) -> Callable:
    """Wraps a command's ``main(argv)``: the start-up guard ends, and a KeyboardInterrupt
    that ``main`` did not handle itself is one line and exit 130."""

    def wrap(main: Callable[..., int]) -> Callable[..., int]:
        @functools.wraps(main)
        def run(argv: list[str] | None = None) -> int:
            try:
                end_startup_guard()
                return main(argv)
            except KeyboardInterrupt:
                print(f"{name}: interrupted", file=sys.stderr)
                return INTERRUPTED

        return run

    return wrap


def missing_modules(modules: dict[str, str]) -> list[str]:
    """Of ``modules`` (import name: distribution name), the distributions that do not
    import (absent, or blocked as ``sys.modules[name] = None``)."""
    missing = []
    for module, distribution in modules.items():
        try:
            importlib.import_module(module)
        except ImportError:
            missing.append(distribution)
    return missing

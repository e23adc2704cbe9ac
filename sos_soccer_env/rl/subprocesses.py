"""Python subprocesses that import the installed package, never a source tree beside them.

``python -m sos_soccer_env...`` puts the working directory first on ``sys.path``. Run
from a checkout after a plain (non-editable) install, that finds the source folder
``sos_soccer_env/`` without its compiled ``_core`` before the installed package, and
every child fails to import. From Python 3.11 on, ``python -P -m`` leaves the working
directory out (and the child still knows it is ``-m MODULE``, as the console scripts'
start-up guard reads it); before 3.11 the module runs through ``runpy`` after the
working directory is dropped.
"""

from __future__ import annotations

import sys

#: ``python -c`` puts "" (the working directory) first on sys.path, unless Python runs
#: with -P or PYTHONSAFEPATH (3.11+), which put nothing there.
_RUN_MODULE = (
    "import runpy, sys\n"
    "if sys.path and sys.path[0] == '':\n"
    "    del sys.path[0]\n"
    "runpy.run_module(sys.argv.pop(1), run_name='__main__', alter_sys=True)\n"
)


def python_module_command(module: str) -> list[str]:
    """The argv that runs ``python -m MODULE`` in this Python with the working directory
    off ``sys.path``; append the module's own arguments."""
    if sys.version_info >= (3, 11):
        return [sys.executable, "-P", "-m", module]
    return runpy_module_command(module)


def runpy_module_command(module: str) -> list[str]:
    """``python -m MODULE`` without the working directory on any Python 3.9+."""
    return [sys.executable, "-c", _RUN_MODULE, module]


def shown(command: list[str]) -> str:
    """A command of ``python_module_command`` as a user would type it, for logs."""
    if command[1:3] == ["-c", _RUN_MODULE]:
        command = ["python", "-m", *command[3:]]
    elif command[1:3] == ["-P", "-m"]:
        command = ["python", *command[1:]]
    return " ".join(command)

"""The ``sos-evolve`` command that ``pip install`` puts on PATH.

Every subcommand runs in Rust (the same code as the ``sos-evolve`` binary of
``cargo install --path evolve``), except ``plot``, which draws with
matplotlib; ``train --plot`` draws the plots at the end of a run.
``train --executor ray [--address ADDR] [--games-per-task N]`` plays every
round on a Ray cluster (``sos_soccer_env.cluster.ray_executor``), with the same results.
"""

from __future__ import annotations

import sys
from pathlib import Path

from sos_soccer_env import _core


def _plot(run_dir: str, out: str | None) -> int:
    from sos_soccer_env.media import plots

    return plots.main([run_dir] + (["--out", out] if out else []))


def _run_dir_of(args: list[str]) -> str | None:
    for flag in ("--out", "--out-dir"):
        if flag in args:
            i = args.index(flag)
            return args[i + 1] if i + 1 < len(args) else None
    if "--resume" in args:
        i = args.index("--resume")
        return args[i + 1] if i + 1 < len(args) else None
    return None


_EXECUTOR_HELP = """
Executor options of this console script (`sos-evolve train` only):
      --executor <local|ray>  Where the games are played (default local); same results
      --address <ADDR>        The Ray cluster: auto, HOST:PORT, ray://... (default:
                              RAY_ADDRESS, else a local Ray)
      --games-per-task <N>    Games in one Ray task (default: about 2 tasks per
                              cluster CPU, at least 16)
"""


def _pop_option(args: list[str], flag: str) -> tuple[str | None, str | None]:
    """Removes ``flag VALUE`` or ``flag=VALUE`` from args: (value, error)."""
    for i, a in enumerate(args):
        if a == flag:
            if i + 1 >= len(args) or args[i + 1].startswith("--"):
                return None, f"{flag} needs a value"
            value = args[i + 1]
            del args[i : i + 2]
            return value, None
        if a.startswith(flag + "="):
            del args[i]
            return a.split("=", 1)[1], None
    return None, None


def _executor_options(args: list[str]) -> tuple[dict | None, str | None]:
    """Takes --executor/--address/--games-per-task out of args: (options or None, error)."""
    got = {}
    for flag in ("--executor", "--address", "--games-per-task"):
        value, err = _pop_option(args, flag)
        if err:
            return None, err
        if value is not None:
            got[flag] = value
    if not got:
        return None, None
    if args[:1] != ["train"]:
        return None, f"{', '.join(got)} only apply to `sos-evolve train`"
    executor = got.get("--executor", "local")
    if executor not in ("local", "ray"):
        return None, f"--executor {executor}: expected local or ray"
    if executor == "local":
        if "--address" in got or "--games-per-task" in got:
            return None, "--address and --games-per-task need --executor ray"
        return None, None
    options: dict = {"address": got.get("--address")}
    if "--games-per-task" in got:
        v = got["--games-per-task"]
        if not v.isdigit() or int(v) < 1:
            return None, f"--games-per-task {v}: expected an integer >= 1"
        options["games_per_task"] = int(v)
    return options, None


def _train_on_ray(args: list[str], options: dict) -> int:
    from sos_soccer_env.cluster import ray_executor as distributed

    try:
        distributed.require_ray()
    except ImportError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    try:
        backend = distributed.RayExecutor(**options)
    except Exception as err:  # a cluster that cannot be reached: say so, no traceback
        print(f"error: cannot start the Ray executor: {err}", file=sys.stderr)
        return 1
    return distributed.train_cli(args, backend)


def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    ray_options, err = _executor_options(args)
    if err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if args[:1] == ["plot"]:
        rest = args[1:]
        if not rest or rest[0].startswith("-"):
            print("usage: sos-evolve plot RUN_DIR [--out DIR]", file=sys.stderr)
            return 2
        out = rest[rest.index("--out") + 1] if "--out" in rest[:-1] else None
        return _plot(rest[0], out)
    want_plots = args[:1] == ["train"] and "--plot" in args
    if want_plots:
        args.remove("--plot")
    if ray_options is not None and not {"-h", "--help"} & set(args):
        code = _train_on_ray(args, ray_options)
    else:
        code = _core.evolve_cli(["sos-evolve", *args])
        if args[:1] == ["train"] and {"-h", "--help"} & set(args):
            print(_EXECUTOR_HELP)
    if code == 0 and want_plots:
        run_dir = _run_dir_of(args) or "runs/default"
        if Path(run_dir).is_dir():
            # The progress plot needs the hall-of-fame tournament (it writes tournament.json).
            code = _core.evolve_cli(["sos-evolve", "tournament", run_dir])
            if code == 0:
                code = _plot(run_dir, None)
            if code == 0:
                run = Path(run_dir)
                print(f"\nchampion:     {run / 'champion.json'}")
                print(f"log:          {run / 'log.jsonl'}")
                print(f"hall of fame: {run / 'hall_of_fame'} (ranked in {run / 'tournament.json'})")
                print(f"plots:        {run / 'plots'}")
                print(
                    f"watch it:     sos-evolve play {run / 'champion.json'} "
                    f"{run / 'hall_of_fame' / 'gen-000000.json'} --replay game.json.gz && "
                    "sos-evolve replay game.json.gz --html game.html"
                )
    return code


if __name__ == "__main__":
    sys.exit(main())

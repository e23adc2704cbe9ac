"""The ``sos-evolve`` command that ``pip install`` puts on PATH.

Every subcommand runs in Rust (the same code as the ``sos-evolve`` binary of
``cargo install --path evolve``), except ``plot``, which draws with
matplotlib; ``train --plot`` draws the plots at the end of a run.
"""

from __future__ import annotations

import sys
from pathlib import Path

from sos_soccer_env import _core


def _plot(run_dir: str, out: str | None) -> int:
    from sos_soccer_env import plots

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


def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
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
    code = _core.evolve_cli(["sos-evolve", *args])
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

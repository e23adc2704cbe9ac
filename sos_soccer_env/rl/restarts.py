"""``sos-baselines restarts``: independent attempts of one training command, the best kept.

::

    sos-baselines restarts --attempts 6 --parallel 2 [--stop-at SCORE] --seed S --out DIR \\
        [train options, e.g. --algo mappo --time-budget 550]

Against a strong opponent a PPO run's outcome appears to depend on its seed more than
on its length (docs/rl-baselines.md: MAPPO's 10-minute runs beat chase on 3 seeds of
5, its 30-minute runs on 1 or 2 of 3). So within a fixed budget several shorter
independent runs, the best by each run's own evaluation kept, reach a strong team
more often than one long run: random restarts.

- Each attempt is one ``sos-baselines train`` process with the train options given,
  in ``DIR/attempt-K/`` with its log in ``DIR/attempt-K.log``. ``--time-budget`` is
  each attempt's training time, so the command takes about ceil(attempts / parallel)
  rounds of that plus the evaluations; nothing caps the total. Attempt K's seed is
  the K-th child of numpy's ``SeedSequence(S)``: independent streams, the attempts of
  seeds S and S + 1 share no run, and more attempts keep the first ones' seeds.
- ``--parallel`` attempts run at once, a round; each process gets ``--threads`` torch
  threads and as many for its other thread pools (OpenMP, MKL, rayon).
- After a round, if an attempt's best evaluation score (``best_eval_score`` in its
  ``run.json``: mean points over ``--eval-opponents``, what its ``best_model``
  maximizes) reached ``--stop-at``, no further round starts.
- The attempt with the highest best score is kept (the lowest K on a tie): its best
  model is copied to ``DIR/best_model.zip`` (IPPO) or ``.pt`` (MAPPO), its curves to
  ``DIR/curves.jsonl`` and ``.png``; ``DIR/restarts.json`` records every attempt
  (seed, score, last evaluation, timesteps, wall time), the chosen one and this
  sitting's rounds and wall time.
- The same command again on DIR goes on: a finished attempt (its ``run.json``) is
  kept, an unfinished one resumes from its last evaluation (``train --resume``; a
  warm-started one, which cannot resume, starts again), so an interruption loses at
  most an evaluation interval of each running attempt. ``--attempts``, ``--parallel``
  and ``--stop-at`` may change between sittings; the seed and the train options may
  not once an attempt has started (another ``--out`` for those). A second command on
  the same DIR at once is refused: the command holds an OS lock (``flock``) on DIR
  while it runs, which the OS releases when it ends however it ends (``rl/files.py``).
- The kept files are copied atomically (``rl/files.py``): a kill at any instant leaves
  ``DIR/best_model`` the previous choice's or the new one's, whole.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from sos_soccer_env.rl import files, resume
from sos_soccer_env.rl.subprocesses import python_module_command, shown
from sos_soccer_env.rl.train_options import (
    add_train_arguments,
    check_train_args,
    ladder_specs,
    require_rl,
)

ARGS_FILE = "restarts-args.json"
RECORD_FILE = "restarts.json"


def attempt_seeds(seed: int, attempts: int) -> list[int]:
    """The attempts' training seeds: ``SeedSequence(seed)``'s children, 31 bits each
    (torch and the env take them as they take any ``--seed``)."""
    import numpy as np

    children = np.random.SeedSequence(seed).spawn(attempts)
    return [int(child.generate_state(1)[0] >> 1) for child in children]


def train_parser() -> argparse.ArgumentParser:
    """The parser of an attempt's options: those of ``sos-baselines train``."""
    p = argparse.ArgumentParser(prog="sos-baselines restarts (train options)")
    add_train_arguments(p)
    return p


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="sos-baselines restarts",
        description="independent attempts of one `sos-baselines train` command, the best "
        "kept; options it does not know are the attempts' train options "
        "(sos-baselines train --help), less --seed, --out and --resume, which it sets for "
        "each attempt. The same command again goes on where it stopped; once an attempt "
        "has started, the seed and the train options are fixed for --out, while "
        "--attempts (not fewer than started), --parallel and --stop-at may change",
        epilog="example: sos-baselines restarts --attempts 6 --parallel 2 --stop-at 0.7 "
        "--seed 0 --out runs/mappo-restarts --algo mappo --time-budget 550 "
        "--timesteps 1000000000000 --eval-every 2000000 (docs/rl-baselines.md, Restarts)",
        allow_abbrev=False,  # a prefix of a train option must reach train, not --out
    )
    p.add_argument("--attempts", type=int, default=6, help="attempts in all (>= 1; default 6)")
    p.add_argument("--parallel", type=int, default=2, help="attempts at once (>= 1; default 2)")
    p.add_argument(
        "--stop-at", type=float, default=None, metavar="SCORE",
        help="start no further round once an attempt's best evaluation score (mean "
        "points over --eval-opponents, 0-1) reached this",
    )  # fmt: skip
    p.add_argument("--seed", type=int, default=0,
                   help="the attempts' seeds derive from it (>= 0; default 0)")  # fmt: skip
    p.add_argument("--out", default="runs/restarts",
                   help="directory of the attempts (default runs/restarts)")  # fmt: skip
    return p


def parse(argv: list[str]) -> tuple[argparse.Namespace, argparse.Namespace, list[str]]:
    """(the restarts options, an attempt's parsed train options, their argv); a
    ``ValueError`` names a bad option."""
    args, train_argv = build_parser().parse_known_args(argv)
    if args.attempts < 1 or args.parallel < 1:
        raise ValueError(
            f"--attempts and --parallel must be >= 1, got {args.attempts} and {args.parallel}"
        )
    if args.seed < 0:
        raise ValueError(f"--seed must be >= 0, got {args.seed}")
    if args.stop_at is not None and not 0.0 < args.stop_at <= 1.0:
        raise ValueError(f"--stop-at is a score in (0, 1], got {args.stop_at}")
    train_args = train_parser().parse_args(train_argv)
    defaults = train_parser().parse_args([])
    for name in ("resume", "seed", "out"):  # also given as a prefix (--see, --ou)
        if getattr(train_args, name) != getattr(defaults, name):
            raise ValueError(f"--{name} is set by the restarts command for each attempt")
    error = check_train_args(train_args)
    if error:
        raise ValueError(error)
    return args, train_args, train_argv


def check_opponents(train_args: argparse.Namespace) -> None:
    """Loads every opponent of the train options once, so that a bad spec or a missing
    file is refused before any attempt starts (``ValueError`` naming it)."""
    from sos_soccer_env.study.league import parse_participant
    from sos_soccer_env.teams.policies import load_policy

    flag = "--opponent" if train_args.opponent is not None else "--opponents"
    given = {flag: ladder_specs(train_args)[0],
             "--eval-opponents": train_args.eval_opponents.split(",")}  # fmt: skip
    for flag, texts in given.items():
        for text in filter(None, texts):
            try:
                load_policy(parse_participant(text)[1])
            except (ValueError, FileNotFoundError) as err:
                raise ValueError(f"{flag} {text!r}: {err}") from None


def attempt_command(out: Path, k: int, seed: int, train_argv: list[str],
                    can_resume: bool = True) -> list[str]:  # fmt: skip
    """Attempt K's train process: ``--resume`` where it stopped after an evaluation,
    else a fresh start (an earlier start that cannot resume is cleared first)."""
    run = out / f"attempt-{k}"
    base = [*python_module_command("sos_soccer_env.rl.baselines"), "train"]
    if can_resume and (run / resume.STATE_FILE).exists():
        return [*base, "--resume", str(run), "--no-progress"]
    if run.exists():
        shutil.rmtree(run)  # no run.json: nothing finished is lost
    return [*base, *train_argv, "--seed", str(seed), "--out", str(run), "--no-progress"]


#: Train options that may differ between sittings: how an attempt reports, and the
#: three the restarts command sets for each attempt itself.
_NOT_FIXED = ("no_progress", "verbose", "record_argv", "resume", "seed", "out")


def _comparable(train_args: argparse.Namespace) -> dict:
    """The train options as parsed that every attempt shares and must keep, the budget
    included (a resumed attempt keeps the budget it started with, so a changed one would
    leave the attempts trained on different budgets)."""
    return {k: v for k, v in sorted(vars(train_args).items()) if k not in _NOT_FIXED}


def _differences(stored: dict, given: dict) -> list[str]:
    """``--name: stored X, given Y`` for each fixed setting that differs."""
    found = []
    if stored.get("seed") != given["seed"]:
        found.append(f"--seed: stored {stored.get('seed')}, given {given['seed']}")
    # An option added since the attempts were stored had the value they ran with.
    old = stored.get("train", {})
    keys = set(old) | set(given["train"])
    old = {**resume.added_later(old), **old} if old else old
    new = given["train"]
    for key in sorted(keys):
        if old.get(key) != new.get(key):
            flag = "--" + key.replace("_", "-")
            found.append(f"{flag}: stored {old.get(key)!r}, given {new.get(key)!r}")
    return found


def _started_attempts(out: Path) -> list[int]:
    """The attempts in ``out`` with anything to keep: a finished run or a state."""
    started = []
    for run in out.glob("attempt-*"):
        number = run.name.removeprefix("attempt-")
        if number.isdigit() and any(
            (run / name).exists() for name in ("run.json", resume.STATE_FILE)
        ):
            started.append(int(number))
    return sorted(started)


def run_attempts(args, train_args, train_argv: list[str], log=print) -> dict:
    """Runs the pending attempts in rounds, keeps the best; ``ValueError``: refused
    (nothing written), ``RuntimeError``: an attempt failed (the others are kept). The
    whole command holds the lock on ``--out``."""
    out = Path(args.out)
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    try:
        with files.lock_directory(out, "sos-baselines restarts"):
            return _run_locked(args, train_args, train_argv, out, log)
    except ValueError:
        if created and not any(out.iterdir()):
            out.rmdir()  # a refused command leaves nothing behind
        raise


def _run_locked(args, train_args, train_argv: list[str], out: Path, log) -> dict:
    fixed = {"seed": args.seed, "train": _comparable(train_args)}
    stored_path = out / ARGS_FILE
    started = _started_attempts(out) if out.is_dir() else []
    if started and stored_path.exists():
        stored = json.loads(stored_path.read_text()).get("fixed", {})
        differences = _differences(stored, json.loads(json.dumps(fixed)))
        if differences:
            raise ValueError(
                f"{out} holds attempts of another seed or other train options "
                f"({'; '.join(differences)}; {stored_path}): give the stored ones to go "
                "on, or another --out"
            )
    if started and started[-1] >= args.attempts:
        raise ValueError(
            f"{out} holds attempt {started[-1]} already, so --attempts must be at least "
            f"{started[-1] + 1} (given {args.attempts}): the best is chosen over all of them"
        )
    settings = {"fixed": fixed, "attempts": args.attempts, "parallel": args.parallel,
                "stop_at": args.stop_at, "train_argv": train_argv}  # fmt: skip
    resume.write_json(stored_path, settings)
    return _run_rounds(args, train_args, train_argv, out, log)


def _run_rounds(args, train_args, train_argv: list[str], out: Path, log) -> dict:
    seeds = attempt_seeds(args.seed, args.attempts)
    threads = str(train_args.threads)
    env = os.environ | {"OMP_NUM_THREADS": threads, "MKL_NUM_THREADS": threads,
                        "RAYON_NUM_THREADS": threads}  # fmt: skip
    start = time.perf_counter()
    finished: dict[int, dict] = {}
    for k in range(args.attempts):
        if (out / f"attempt-{k}" / "run.json").exists():
            finished[k] = json.loads((out / f"attempt-{k}" / "run.json").read_text())
    rounds, failed = 0, []
    pending = [k for k in range(args.attempts) if k not in finished]
    while pending and not failed and not _reached(finished, args.stop_at):
        batch, pending = pending[: args.parallel], pending[args.parallel :]
        rounds += 1
        processes = []
        try:
            for k in batch:
                command = attempt_command(out, k, seeds[k], train_argv,
                                          can_resume=not train_args.warm_start)  # fmt: skip
                log_file = open(out / f"attempt-{k}.log", "a")
                log(f"attempt {k} (seed {seeds[k]}): {shown(command)}")
                process = subprocess.Popen(command, stdout=log_file, stderr=subprocess.STDOUT,
                                           env=env)  # fmt: skip
                processes.append((k, process, log_file))
            for k, process, _ in processes:
                code = process.wait()
                run_json = out / f"attempt-{k}" / "run.json"
                if code != 0 or not run_json.exists():
                    failed.append(f"attempt {k} exited with {code}"
                                  + ("" if code else " and no run.json")
                                  + _last_line(out / f"attempt-{k}.log")
                                  + f" (its log: {out}/attempt-{k}.log)")  # fmt: skip
                    continue
                finished[k] = json.loads(run_json.read_text())
                log(f"attempt {k}: best evaluation score {finished[k]['best_eval_score']}")
        finally:  # an interrupted command takes its attempts with it (they resume later)
            for _, process, log_file in processes:
                if process.poll() is None:
                    process.terminate()
                    process.wait()
                log_file.close()
    record = _record(args, train_args, seeds, finished, out, rounds, start) if finished else None
    if failed:
        raise RuntimeError("; ".join(failed))
    return record


def _record(args, train_args, seeds, finished, out: Path, rounds: int, start: float) -> dict:
    """Keeps the best attempt's model and curves in ``out`` and writes restarts.json."""
    chosen = max(finished, key=lambda k: (finished[k]["best_eval_score"], -k))
    suffix = ".pt" if train_args.algo == "mappo" else ".zip"
    chosen_dir = out / f"attempt-{chosen}"
    files.copy(chosen_dir / f"best_model{suffix}", out / f"best_model{suffix}")
    for name in ("curves.jsonl", "curves.png"):
        if (chosen_dir / name).exists():
            files.copy(chosen_dir / name, out / name)
        elif (out / name).exists():
            (out / name).unlink()  # another attempt's, no longer the kept one
    record = {
        "algo": train_args.algo,
        "seed": args.seed,
        "settings": json.loads((out / ARGS_FILE).read_text()),
        "chosen": chosen,
        "best_model": str(out / f"best_model{suffix}"),
        "attempts": [
            {
                "attempt": k,
                "seed": seeds[k],
                "ran": k in finished,
                **{key: finished[k][key] if k in finished else None
                   for key in ("best_eval_score", "last_eval", "timesteps", "wall_s")},
            }  # fmt: skip
            for k in range(args.attempts)
        ],
        "rounds_this_sitting": rounds,
        "wall_s_this_sitting": round(time.perf_counter() - start, 1),
    }
    resume.write_json(out / RECORD_FILE, record)
    return record


def _last_line(log: Path) -> str:
    """The last line of an attempt's log (its error, as a rule), quoted for a message."""
    lines = [line for line in log.read_text(errors="replace").splitlines() if line.strip()]
    return f": {lines[-1].strip()}" if lines else ""


def _reached(finished: dict[int, dict], stop_at: float | None) -> bool:
    return stop_at is not None and any(
        r["best_eval_score"] >= stop_at for r in finished.values()
    )


def oversubscription(parallel: int, threads: int) -> str | None:
    """A warning when ``parallel`` attempts of ``threads`` torch threads each ask for more
    threads than this process has cores (None when they fit)."""
    from sos_soccer_env.teams.threads import threads_per_worker, usable_cores

    if threads <= threads_per_worker(parallel):
        return None
    return (f"{parallel} attempts at once x --threads {threads} ask for {parallel * threads} "
            f"threads on {usable_cores()} usable cores; --threads "
            f"{threads_per_worker(parallel)} fits (on busy cores more threads are slower)")


def main(argv: list[str]) -> int:
    try:
        args, train_args, train_argv = parse(argv)
    except ValueError as err:
        print(f"sos-baselines restarts: {err}", file=sys.stderr)
        return 2
    warning = oversubscription(args.parallel, train_args.threads)
    if warning:
        print(f"sos-baselines restarts: {warning}", file=sys.stderr)
    try:
        # What the attempts need (they run with --no-progress), before anything starts.
        require_rl(argparse.Namespace(**{**vars(train_args), "no_progress": True}),
                   command="restarts")  # fmt: skip
        check_opponents(train_args)
        record = run_attempts(args, train_args, train_argv,
                              log=lambda m: print(m, file=sys.stderr, flush=True))  # fmt: skip
    except ValueError as err:
        print(f"sos-baselines restarts: {err}", file=sys.stderr)
        return 2
    except RuntimeError as err:
        print(f"sos-baselines restarts: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("sos-baselines restarts: interrupted; the same command again goes on (finished "
              "attempts are kept, the others resume from their last evaluation)",
              file=sys.stderr)  # fmt: skip
        return 130
    print(record_text(record, Path(args.out)))
    return 0


def record_text(record: dict, out: Path) -> str:
    """The lines the command ends with: each attempt's best score and the one kept
    (``restarts.json`` holds every figure)."""
    rounds = record["rounds_this_sitting"]
    lines = [f"sos-baselines restarts: {sum(a['ran'] for a in record['attempts'])} of "
             f"{len(record['attempts'])} attempts trained, {rounds} round"
             f"{'' if rounds == 1 else 's'} in this sitting "
             f"({record['wall_s_this_sitting']:.0f} s)"]  # fmt: skip
    for a in record["attempts"]:
        score = "not run" if not a["ran"] else f"best evaluation score {a['best_eval_score']}"
        lines.append(f"attempt {a['attempt']} (seed {a['seed']}): {score}")
    lines.append(f"kept attempt {record['chosen']}: {record['best_model']}; "
                 f"every figure: {out / RECORD_FILE}")  # fmt: skip
    return "\n".join(lines)

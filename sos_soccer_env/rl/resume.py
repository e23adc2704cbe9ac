"""Going on with a baseline's run after it stopped: ``sos-baselines train --resume DIR``.

A run writes ``args.json`` (its arguments) when it starts, and after every evaluation
``resume.json`` with the learner's file (``resume-<timesteps>.zip`` or ``.pt``: the
weights and the optimizer's state), the timesteps, the training seconds spent, the
evaluations' record and best score, the opponent schedule (stage, promotions, every
opponent's record, the snapshots in ``pool/``), the curriculum's stage and checks
(``rl/curriculum.py``) and when the next evaluation and snapshot are due. ``--resume
DIR`` rebuilds the run from them, in the game of the curriculum's stage it was at, and
trains on to ``--timesteps`` or ``--time-budget`` (counted over all sittings), so a
crash or a Ctrl-C loses at most the training since the last evaluation. The games after a resume
are drawn afresh (new match seeds), so a resumed run is not bit-identical to an
uninterrupted one; the curves and counts go on where they were.

Every file is written atomically (``rl/files.py``), in an order where a kill at
any instant leaves a best model that loads and is the best so far: after an
evaluation its records go into ``curves.jsonl``; if it is the best so far, its
model into ``best-<timesteps>`` (beside the kept ``best_model``); the learner into
``resume-<timesteps>``; then ``resume.json`` names both (the commit: a kill before
it resumes from the evaluation before, whose records, best score and best model are
all still there); only then ``best_model`` becomes the new best (``finish_commit``,
which ``--resume`` repeats, so a kill between the commit and it loses nothing).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import IO, Any, Callable

from sos_soccer_env.rl import files

ARGS_FILE = "args.json"
STATE_FILE = "resume.json"
#: What a resume may change: how much longer to train, and the output.
MAY_CHANGE = ("time_budget", "timesteps", "no_progress", "verbose", "resume", "record_argv")


def added_later(stored: dict[str, Any]) -> dict[str, Any]:
    """The options added after ``stored`` (a run's arguments) may have been written
    without them, at the values such a run had: the whistle a termination, MAPPO's
    critic the team's, no curriculum."""
    return {"whistle": "termination", "scenario": None,
            "critic": "team" if stored.get("algo") == "mappo" else "player",
            "curriculum": None, "curriculum_success": 0.8, "curriculum_games": 20}  # fmt: skip


def write_text_atomic(path: Path, text: str) -> None:
    """Writes through a synced temporary file: a crash leaves the old file or the new one."""
    files.write_text(path, text)


def write_json(path: Path, data: Any) -> None:
    files.write_json(path, data)


def save_args(out: Path, args: argparse.Namespace) -> None:
    write_json(out / ARGS_FILE, {k: v for k, v in vars(args).items() if k not in MAY_CHANGE})


def resumed_args(args: argparse.Namespace, defaults: dict[str, Any]) -> argparse.Namespace:
    """The run's stored arguments with the few a resume may change taken from ``args``
    where given; any other flag given differently from the stored run is an error."""
    out = Path(args.resume)
    if not (out / ARGS_FILE).exists() or not (out / STATE_FILE).exists():
        raise ValueError(
            f"--resume {out}: no run to go on with there ({ARGS_FILE} and {STATE_FILE} are "
            "written by a run from its first evaluation on)"
        )
    stored = json.loads((out / ARGS_FILE).read_text())
    if stored.get("warm_start"):
        raise ValueError(
            f"--resume {out}: a warm-started run cannot be resumed (its anchor needs the "
            "teacher's games); start it again"
        )
    given = vars(args)
    stored = {**added_later(stored), **stored}
    changed = sorted(
        k for k, v in given.items()
        if k not in MAY_CHANGE and k not in ("out", "command")
        and v != defaults.get(k) and v != stored.get(k)
    )  # fmt: skip
    if changed:
        flags = ", ".join("--" + k.replace("_", "-") for k in changed)
        raise ValueError(
            f"--resume {out}: {flags} differ from the stored run; only --time-budget and "
            "--timesteps may change"
        )
    merged = {**given, **stored}
    for key in ("time_budget", "timesteps"):
        if given[key] != defaults.get(key):
            merged[key] = given[key]
        elif key in stored.get("_sitting", {}):
            merged[key] = stored["_sitting"][key]
    merged["out"] = str(out)
    merged["resume"] = str(out)
    merged["record_argv"] = given.get("record_argv", False)
    merged.pop("_sitting", None)
    return argparse.Namespace(**merged)


def remember_budget(out: Path, args: argparse.Namespace) -> None:
    """Keeps this sitting's budget in ``args.json``, so a resume without the flags goes
    on to the same end."""
    path = out / ARGS_FILE
    stored = json.loads(path.read_text())
    stored["_sitting"] = {"time_budget": args.time_budget, "timesteps": args.timesteps}
    write_json(path, stored)


def schedule_state(schedule) -> dict[str, Any]:
    return {
        "stage": schedule.stage,
        "promotions": list(schedule.promotions),
        "record": {o.name: {"games": o.games, "points": o.points, "recent": list(o.recent),
                            "by_goals": list(o.by_goals), "by_fitness": list(o.by_fitness)}
                   for o in schedule.pool()},  # fmt: skip
        "snapshots": [o.name for o in schedule.snapshots],
    }


def restore_schedule(schedule, state: dict[str, Any], out: Path, team_class, suffix: str):
    """Puts the saved stage, records and snapshots back; a snapshot ``self@T`` is
    ``team_class.load`` of its file in ``out/pool`` (``suffix``: ``.zip``, ``.pt``)."""
    schedule.stage = state["stage"]
    schedule.promotions = list(state["promotions"])
    schedule.snapshots = []
    for name in state["snapshots"]:
        team = team_class.load(snapshot_file(out, name, suffix), normalize=True)
        team.name = name
        schedule.add_snapshot(name, team)
    for opponent in schedule.pool():
        record = state["record"].get(opponent.name)
        if record:
            opponent.games = record["games"]
            opponent.points = record["points"]
            opponent.recent = list(record["recent"])
            # Saved before the W/D/L records were kept: they start from nothing.
            opponent.by_goals = list(record.get("by_goals", [0, 0, 0]))
            opponent.by_fitness = list(record.get("by_fitness", [0, 0, 0]))


def snapshot_file(out: Path, name: str, suffix: str) -> Path:
    """``self@T``'s file in ``pool/``."""
    return out / "pool" / f"snapshot-{int(name.split('@')[1]):09d}{suffix}"


def save_state(out: Path, timesteps: int, write_model: Callable[[IO[bytes]], Any], suffix: str,
               best_model: Callable[[IO[bytes]], Any] | None = None,
               **state: Any) -> None:  # fmt: skip
    """Commits an evaluation (its records already in ``curves.jsonl``): ``best_model``
    (a ``write(file)`` of the model, when it is the best so far) into
    ``best-<timesteps>``, ``write_model`` (the learner) into ``resume-<timesteps>``,
    then ``resume.json`` naming both, then ``finish_commit``. A kill before
    ``resume.json`` leaves the previous commit whole (the new files are not named)."""
    ts = int(timesteps)
    best_file = None
    if (out / STATE_FILE).exists():
        best_file = json.loads((out / STATE_FILE).read_text()).get("best_file")
    if best_model is not None:
        best_file = f"best-{ts:012d}{suffix}"
        files.write_atomic(out / best_file, best_model)
    model = out / f"resume-{ts:012d}{suffix}"
    files.write_atomic(model, write_model)
    write_json(out / STATE_FILE,
               {"timesteps": ts, "model": model.name, "best_file": best_file, **state})  # fmt: skip
    finish_commit(out)


def finish_commit(out: Path) -> None:
    """After ``resume.json``: ``best_model`` is the best file it names, and the learner
    and best files it does not name go (idempotent: ``--resume`` runs it again)."""
    state = json.loads((out / STATE_FILE).read_text())
    suffix = Path(state["model"]).suffix
    best_file = state.get("best_file")  # None: a run written before it was kept
    if best_file is not None:
        best, kept = out / best_file, out / f"best_model{suffix}"
        if not (kept.exists() and kept.samefile(best)):
            files.publish(best, kept)
    for pattern, keep in ((f"resume-*{suffix}", state["model"]), (f"best-*{suffix}", best_file)):
        for old in out.glob(pattern):
            if old.name != keep:
                old.unlink()


def recover(out: Path) -> None:
    """Before a resumed run goes on (under its lock, its checks passed): a commit that a
    kill interrupted is finished, and temporary files a killed writer left go."""
    files.remove_stale_temporaries(out)
    finish_commit(out)


def load_state(out: Path) -> dict[str, Any]:
    state = json.loads((out / STATE_FILE).read_text())
    state["model_path"] = out / state["model"]
    return state


def trim_curves(path: Path, timesteps: int) -> list[str]:
    """Drops the evaluations recorded after the saved state (they are redone), and a
    line a kill cut short (runs written before curves were written atomically); returns
    the lines kept."""
    kept = []
    for line in path.read_text().splitlines() if path.exists() else []:
        try:
            record = json.loads(line)
        except ValueError:
            continue
        if isinstance(record, dict) and record.get("timesteps", timesteps + 1) <= timesteps:
            kept.append(line)
    write_text_atomic(path, "".join(x + "\n" for x in kept))
    return kept

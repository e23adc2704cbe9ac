"""The files an RL run keeps (issue 39, items 11 and 12): a kill at every write leaves a
best model that loads and is the best so far, and a run's directory has one command
at a time.

The kill test records one tiny training run's file operations with an audit hook
(``sys.addaudithook``: every open for writing, rename, link and removal in the run's
directory) and rebuilds the directory as a SIGKILL at each of them would leave it:
just before the operation, and for a file being written, with only half of it written
(what a kill in the middle of a write leaves on disk). Each of those states is then
checked as a user would find it (the best model loads and is no better than the
evaluations the run kept) and resumed to the end (the best model then is the best of
the run's curves, rescored from its file).
"""

import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from sos_soccer_env.rl import files

# -- atomic writes ------------------------------------------------------------------------


def test_an_atomic_write_that_fails_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "run.json"
    files.write_json(path, {"a": 1})

    def fails(f):
        f.write(b"half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        files.write_atomic(path, fails)
    assert json.loads(path.read_text()) == {"a": 1}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.json"]


def test_publish_and_copy_replace_the_destination_whole(tmp_path):
    source, kept = tmp_path / "best-1.zip", tmp_path / "best_model.zip"
    files.write_bytes(kept, b"old")
    files.write_bytes(source, b"new model")
    files.publish(source, kept)
    assert kept.read_bytes() == b"new model" and source.exists()
    files.copy(source, tmp_path / "copy.zip")
    assert (tmp_path / "copy.zip").read_bytes() == b"new model"
    (tmp_path / ".x.zip.123.tmp").write_bytes(b"torn")
    files.remove_stale_temporaries(tmp_path)
    assert not (tmp_path / ".x.zip.123.tmp").exists()


# -- the lock ----------------------------------------------------------------------------

HOLD = """
import sys, time
from sos_soccer_env.rl import files
with files.lock_directory(sys.argv[1], "test"):
    print("locked", flush=True)
    time.sleep(600)
"""


def hold_lock(directory: Path) -> subprocess.Popen:
    """Another process holding ``directory``'s lock (until it is killed)."""
    process = subprocess.Popen([sys.executable, "-c", HOLD, str(directory)],
                               stdout=subprocess.PIPE, text=True)  # fmt: skip
    assert process.stdout.readline().strip() == "locked"
    return process


def tree(directory: Path) -> dict:
    return {p.relative_to(directory): p.read_bytes() for p in directory.rglob("*") if p.is_file()}


TINY = ["--num-matches", "1", "--n-steps", "16", "--batch-size", "88", "--n-epochs", "1",
        "--max-cycles", "20", "--hidden", "8", "--eval-seeds", "2", "--snapshot-every",
        "100000", "--checkpoint-every", "100000", "--opponent", "chase", "--no-progress",
        "--threads", "1"]  # fmt: skip


def test_a_second_train_on_a_directory_in_use_is_refused_until_its_holder_dies(tmp_path,
                                                                               capsys):  # fmt: skip
    """Two ``sos-baselines train --resume D`` at once: the second is one line naming D,
    exit 2, and changes nothing; once the first process is gone (SIGKILL: the OS
    drops its lock) the directory trains again."""
    pytest.importorskip("stable_baselines3")
    from sos_soccer_env.rl import baselines

    out = tmp_path / "run"
    assert baselines.main(["train", *TINY, "--timesteps", "100", "--eval-every", "50",
                           "--eval-opponents", "still", "--out", str(out)]) == 0  # fmt: skip
    before = tree(out)
    holder = hold_lock(out)
    try:
        capsys.readouterr()
        resume = ["train", "--resume", str(out), "--timesteps", "300"]
        assert baselines.main(resume) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and f"{out} is in use by another sos-baselines" in err
        assert tree(out) == before
        assert baselines.main(["train", *TINY, "--timesteps", "100", "--out", str(out)]) == 2
        assert tree(out) == before
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
    assert baselines.main(resume) == 0
    steps = [json.loads(x)["timesteps"] for x in (out / "curves.jsonl").read_text().splitlines()]
    assert steps == sorted(set(steps))  # every evaluation once


def test_restarts_hold_an_os_lock_on_their_directory(tmp_path, capsys):
    pytest.importorskip("torch")
    from sos_soccer_env.rl import restarts

    out = tmp_path / "r"
    out.mkdir()
    holder = hold_lock(out)
    try:
        assert restarts.main(["--attempts", "1", "--out", str(out), "--algo", "mappo", *TINY,
                              "--timesteps", "100", "--eval-opponents", "still"]) == 2  # fmt: skip
        err = capsys.readouterr().err
        assert f"{out} is in use by another sos-baselines restarts command" in err
        assert not any(out.iterdir())
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
    # A lock file deleted under a running command would let a second one in; the
    # directory itself is locked, and no file is left behind.
    with files.lock_directory(out, "x"):
        with pytest.raises(files.DirectoryBusy, match="in use by another y command"):
            with files.lock_directory(out, "y"):
                pass
    assert not any(out.iterdir())


# -- a kill at every write -----------------------------------------------------------------

_RECORDING: dict = {"root": None}
_WRITE_FLAGS = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_TRUNC | os.O_APPEND


def _audit(event: str, args: tuple) -> None:
    recording = _RECORDING
    root = recording["root"]
    if root is None or recording.get("busy"):
        return
    if event == "open":
        path, mode, flags = args
        writing = (isinstance(mode, str) and any(c in mode for c in "wax+")) or (
            isinstance(flags, int) and flags & _WRITE_FLAGS
        )
        paths = [path] if writing else []
    elif event in ("os.rename", "os.link", "shutil.copyfile"):
        paths = [args[1]]
    elif event in ("os.remove", "shutil.rmtree"):
        paths = [args[0]]
    else:
        return
    paths = [Path(os.fsdecode(p)) for p in paths if isinstance(p, (str, bytes, os.PathLike))]
    touched = [p for p in paths if root in p.absolute().parents and "tb" not in p.parts]
    if not touched:
        return
    recording["busy"] = True
    try:
        recording["states"].append((event, str(touched[0].relative_to(root)), _snapshot(root)))
    finally:
        recording["busy"] = False


def start_recording(root: Path) -> None:
    """Records the file operations in ``root`` from now until ``_RECORDING["root"]`` is
    None (an audit hook cannot be removed: it is added once and then idles)."""
    if not _RECORDING.get("hooked"):
        sys.addaudithook(_audit)
        _RECORDING["hooked"] = True
    _RECORDING.update(root=root, states=[])


def _snapshot(root: Path) -> dict:
    return {
        str(p.relative_to(root)): p.read_bytes()
        for p in root.rglob("*")
        if p.is_file() and "tb" not in p.relative_to(root).parts
    }


def crash_states(root: Path, states: list) -> list[tuple[str, dict]]:
    """(what was happening, the files) for a kill before each operation and, for each
    file opened for writing, in the middle of writing it."""
    final = _snapshot(root)
    found = []
    for i, (event, path, files_then) in enumerate(states):
        found.append((f"before {event} {path}", files_then))
        if event == "open":
            after = states[i + 1][2] if i + 1 < len(states) else final
            if path in after:
                torn = dict(after)
                torn[path] = after[path][: len(after[path]) // 2]
                found.append((f"in the middle of writing {path}", torn))
    return found


def score(records: dict) -> float:
    from sos_soccer_env.rl.evaluation import Evaluator

    return Evaluator.score(records)


def curve_scores(path: Path) -> dict[int, float]:
    """Each evaluation's score (its records' mean points) from ``curves.jsonl``."""
    by_step: dict[int, dict] = {}
    for line in path.read_text().splitlines():
        r = json.loads(line)
        by_step.setdefault(r["timesteps"], {})[r["opponent"]] = r
    return {t: score(records) for t, records in by_step.items()}


def rescore(model: Path, algo: str, opponents: list[str], seeds: int, max_cycles: int) -> float:
    """The model's score on the run's evaluation games, from its file (the games are
    the same bit for bit: fixed seeds, a deterministic learner)."""
    from sos_soccer_env.rl.evaluation import EVAL_FIRST_SEED, against_opponents
    from sos_soccer_env.teams.policies import load_policy

    team = load_policy(f"{'ppo' if algo == 'ippo' else 'mappo'}:{model}")
    policies = [(name, load_policy(name)) for name in opponents]
    seeds_list = [EVAL_FIRST_SEED + i for i in range(seeds)]
    return score(against_opponents(team, policies, seeds_list, max_cycles))


@pytest.mark.parametrize("algo", ["ippo", "mappo"])
def test_a_kill_at_every_write_leaves_a_loadable_best_model_that_is_the_best_so_far(tmp_path, algo):
    pytest.importorskip("stable_baselines3")
    if algo == "mappo":
        pytest.importorskip("torchrl")
    from sos_soccer_env.rl import baselines

    suffix = ".zip" if algo == "ippo" else ".pt"
    opponents, seeds, cycles = ["still", "random"], 2, 20
    out = (tmp_path / "run").absolute()
    # A high learning rate: the scores go up and down (a worse model could replace a
    # better one), 5 evaluations.
    command = ["train", "--algo", algo, *TINY, "--timesteps", "700", "--eval-every", "170",
               "--learning-rate", "0.05", "--eval-opponents", ",".join(opponents),
               "--seed", "4"]  # fmt: skip
    start_recording(out)
    try:
        assert baselines.main([*command, "--out", str(out)]) == 0
    finally:
        _RECORDING["root"] = None
    states = crash_states(out, _RECORDING["states"])
    final_scores = curve_scores(out / "curves.jsonl")
    assert len(set(final_scores.values())) > 1, final_scores  # a best to get wrong
    assert len(states) > 20

    resumed_kinds, resumed = set(), 0
    for k, (moment, state) in enumerate(states):
        run = tmp_path / f"kill-{k}"
        run.mkdir()
        for name, data in state.items():
            (run / name).parent.mkdir(parents=True, exist_ok=True)
            (run / name).write_bytes(data)
        best = run / f"best_model{suffix}"
        committed = json.loads(state["resume.json"]) if "resume.json" in state else None
        # As the user finds it: a best model that loads, never one of an evaluation the
        # run did not keep (better than its record).
        if best.exists():
            got = rescore(best, algo, opponents, seeds, cycles)
            assert committed is not None, moment
            assert got <= committed["best"], (moment, got, committed["best"])
        elif committed is not None:  # the first commit, just before its best is published
            assert (run / committed["best_file"]).exists(), moment
        if committed is None:
            continue
        # Resumed: once per kind of moment (in CI), or every one (SOS_KILL_RESUME_ALL=1).
        kind = moment_kind(moment)
        if kind in resumed_kinds and not os.environ.get("SOS_KILL_RESUME_ALL"):
            continue
        resumed_kinds.add(kind)
        resumed += 1
        assert baselines.main(["train", "--resume", str(run), "--no-progress"]) == 0, moment
        scores = curve_scores(run / "curves.jsonl")
        assert list(scores) == sorted(scores), moment  # every evaluation once, in order
        record = json.loads((run / "run.json").read_text())
        got = rescore(best, algo, opponents, seeds, cycles)
        assert got == max(scores.values()) == pytest.approx(record["best_eval_score"],
                                                            abs=1e-4), moment  # fmt: skip
    assert len(resumed_kinds) >= 10
    print(f"{algo}: {len(states)} kill states checked, {resumed} resumed", file=sys.stderr)


def moment_kind(moment: str) -> tuple[str, str]:
    """A moment's operation and the kind of its file: ``('os.rename', 'best-N.zip')``."""
    words = moment.split(" ")
    what = "torn" if moment.startswith("in the middle") else words[1]
    name = re.sub(r"\.\d+\.tmp$", "", words[-1]).lstrip(".")
    return what, re.sub(r"\d+", "N", name)


def test_the_kill_states_of_an_in_place_write_are_torn(tmp_path):
    """The recorder itself: a file written in place is seen half written."""
    root = (tmp_path / "r").absolute()
    root.mkdir()
    start_recording(root)
    try:
        (root / "a.json").write_text("0123456789")
        files.write_text(root / "b.json", "abcdef")
    finally:
        _RECORDING["root"] = None
    states = dict(crash_states(root, _RECORDING["states"]))
    assert states["in the middle of writing a.json"]["a.json"] == b"01234"
    torn = [s for m, s in states.items() if m.startswith("in the middle of writing .b.json")]
    assert torn and all(s.get("b.json") in (None, b"abcdef") for s in states.values())

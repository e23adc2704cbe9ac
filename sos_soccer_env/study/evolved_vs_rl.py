"""Evolved teams against RL baselines at equal budgets: ``sos-study`` (docs/evolved-vs-rl.md).

    sos-study CONFIG --out DIR [--quick] [--parallel N]

CONFIG is a TOML file (docs/evolved-vs-rl/study.toml): the arms (each a trainer,
``evolve`` for ``sos-evolve train`` or ``rl`` for ``sos-baselines train``, with its
flags), the training seeds, the budget and the measurements. The command

1. trains every arm and seed that DIR does not hold finished yet, in
   ``DIR/runs/ARM-sSEED``, ``parallel`` runs at a time with one thread each; every run
   gets the same training time (``budget_s``: ``--time-budget`` of either trainer,
   which counts neither the GA's nor the baselines' evaluation games). A run cut
   short goes on from its last checkpoint (GA) or evaluation (RL: ``--resume``);
2. measures every run's progress on the same games: the baselines evaluate
   themselves during training (``curves.jsonl``), and the evolved runs' hall-of-fame
   champions at about log-spaced generations play the same opponents on the same
   seeds afterwards (``rl.evaluation.against_opponents``: both sides, noise on, 1 m
   start jitter, seeds from 900 000);
3. plays a league (``study.league.run_league``, with alpha-rank) of every run's best
   team (its best evaluation), the bot ladder and the reference team on fresh seeds;
4. plays every arm's best teams against one fixed opponent on fresh seeds for the
   behaviour: guideline counts, goals, the share of player time outside the field
   lines; and records one replay an arm with its web viewer;
5. writes ``DIR/study.json`` (every figure), ``DIR/report.md`` (the tables: at the end
   of the budget, at equal player-steps and at each of ``compare_at_s`` training
   seconds), ``DIR/curves.png`` and ``DIR/league.*``.

Budgets are counted in player-steps, the players the simulator steps (both teams: a
game is 300 x 22 = 6 600), and in training seconds. An RL timestep is one learner
player-cycle, so an RL run's player-steps are twice its timesteps. Every run gets the
same seconds; the curves put all arms on both axes, so the comparison at equal
player-steps is read off the same runs.

``--quick`` applies the config's ``[quick]`` table (a few seconds a run, for CI): the
same code path at toy sizes.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from sos_soccer_env import console
from sos_soccer_env.rl.resume import write_json, write_text_atomic
from sos_soccer_env.rl.subprocesses import python_module_command

PLAYER_STEPS_PER_GAME = 300 * 22
TRAINERS = ("evolve", "rl")
#: The study's settings and their defaults (an arm table is separate).
DEFAULTS: dict[str, Any] = {
    "seeds": [0, 1, 2],
    "budget_s": 600.0,
    "parallel": 2,
    "ladder": ["still", "random", "chase"],
    "reference": "reference=evolved:docs/champions/default.json",
    "eval_seeds": 10,
    "ga_eval_points": 16,
    "ga_hall_of_fame_interval": 10,
    "rl_eval_every": 1_000_000,
    "league_extra": [],
    "league_seeds": 10,
    "league_first_seed": 100_000,
    "behaviour_opponent": "chase",
    "behaviour_seeds": 10,
    "behaviour_first_seed": 200_000,
    # Flags added to every arm of a trainer (the quick mode's smaller batches).
    "rl_args": [],
    "evolve_args": [],
    # The arms to train and measure, by name (empty: every [arms.NAME]).
    "run_arms": [],
    # Training seconds (at most budget_s) where every arm is also compared: the budgets
    # "from a few minutes up to" budget_s, read off the same runs.
    "compare_at_s": [],
}
#: League teams beyond the runs and the reference: the whole bot ladder.
LEAGUE_BOTS = ["still", "random", "chase", "positional", "passing"]


# -- the config -------------------------------------------------------------------------


def _toml(path: Path) -> dict:
    try:
        import tomllib
    except ImportError:  # Python < 3.11
        import tomli as tomllib  # type: ignore[no-redef]
    try:
        return tomllib.loads(path.read_text())
    except OSError as err:
        raise ValueError(f"cannot read the study config {path}: {err.strerror}") from None
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"the study config {path} is not valid TOML: {err}") from None


#: What each setting must be: (test, description for the error).
_KINDS = {
    "a number > 0": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0,
    "an integer >= 1": lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 1,
    "an integer >= 0": lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 0,
    "a string": lambda v: isinstance(v, str) and bool(v),
    "a list of strings": lambda v: isinstance(v, list) and all(isinstance(x, str) for x in v),
    "a list of numbers > 0": lambda v: isinstance(v, list) and all(
        isinstance(x, (int, float)) and not isinstance(x, bool) and x > 0 for x in v),
    "a non-empty list of distinct integers": lambda v: isinstance(v, list) and bool(v)
    and all(isinstance(x, int) and not isinstance(x, bool) for x in v)
    and len(set(v)) == len(v),
}  # fmt: skip
SETTING_KINDS = {
    "seeds": "a non-empty list of distinct integers", "budget_s": "a number > 0",
    "parallel": "an integer >= 1", "ladder": "a list of strings", "reference": "a string",
    "eval_seeds": "an integer >= 1", "ga_eval_points": "an integer >= 1",
    "ga_hall_of_fame_interval": "an integer >= 1", "rl_eval_every": "an integer >= 1",
    "league_extra": "a list of strings", "league_seeds": "an integer >= 1",
    "league_first_seed": "an integer >= 0", "behaviour_opponent": "a string",
    "behaviour_seeds": "an integer >= 1", "behaviour_first_seed": "an integer >= 0",
    "rl_args": "a list of strings", "evolve_args": "a list of strings",
    "run_arms": "a list of strings", "compare_at_s": "a list of numbers > 0",
}  # fmt: skip


#: A word of a setting or an arm's flags names a file when it ends so (after an optional
#: ``NAME=`` and a policy kind such as ``evolved:``).
FILE_SUFFIXES = (".json", ".json.gz", ".toml", ".zip", ".pt")
_POLICY_KINDS = ("evolved:", "ppo:", "mappo:")


def relative_to_config(text: str, folder: Path) -> str:
    """``text`` with each file it names (comma-separated items, each ``[NAME=][KIND:]PATH``)
    read relative to ``folder``, the config file's: ``evolved:../champions/a.json`` in
    ``docs/evolved-vs-rl/x.toml`` is ``evolved:docs/champions/a.json``. Absolute paths,
    bots and flags stay as they are."""
    items = []
    for item in text.split(","):
        name, eq, spec = item.partition("=") if "=" in item else ("", "", item)
        kind = next((k for k in _POLICY_KINDS if spec.startswith(k)), "")
        file = spec[len(kind) :]
        if file.endswith(FILE_SUFFIXES) and not Path(file).is_absolute():
            file = os.path.normpath(folder / file)
        items.append(f"{name}{eq}{kind}{file}")
    return ",".join(items)


def _paths_relative_to_config(table: dict, folder: Path) -> None:
    """Reads every file a table's settings name relative to the config's folder, in place."""
    for key, value in table.items():
        if isinstance(value, str):
            table[key] = relative_to_config(value, folder)
        elif isinstance(value, list):
            table[key] = [relative_to_config(v, folder) if isinstance(v, str) else v
                          for v in value]  # fmt: skip


def load_config(path: str | Path, quick: bool = False) -> dict:
    """The study's settings: the defaults, the file, then (``quick``) its ``[quick]``
    table. Unknown keys, bad values and arms without a known trainer are errors that
    name what is allowed; the ``[quick]`` table is checked either way. The files the
    config names (teams, an arm's ``--config``) are relative to the config file."""
    path = Path(path)
    raw = _toml(path)
    for table in (raw, raw.get("quick"), *(raw.get("arms") or {}).values()):
        if isinstance(table, dict):
            _paths_relative_to_config(table, path.parent)
    quick_table = raw.pop("quick", {})
    arms = raw.pop("arms", None)
    merged = {}
    for source, tables in (("", (raw,)), ("[quick] ", (raw, quick_table))):
        config = dict(DEFAULTS)
        for table in tables:
            unknown = sorted(set(table) - set(DEFAULTS))
            if unknown:
                raise ValueError(
                    f"{path}: unknown {source}setting(s) {unknown}; allowed: {sorted(DEFAULTS)}"
                )
            config.update(table)
        for key, kind in SETTING_KINDS.items():
            if not _KINDS[kind](config[key]):
                raise ValueError(f"{path}: {source}{key} must be {kind}, got {config[key]!r}")
        budgets = config["compare_at_s"]
        if len({f"{b:g}" for b in budgets}) != len(budgets):  # the tables' names
            raise ValueError(f"{path}: {source}compare_at_s {budgets} names a budget twice")
        beyond = [b for b in budgets if b > config["budget_s"]]
        if beyond:
            raise ValueError(
                f"{path}: {source}compare_at_s {beyond} beyond budget_s "
                f"{config['budget_s']}: a run has no evaluation there"
            )
        merged[source] = config
    config = merged["[quick] " if quick else ""]
    if not isinstance(arms, dict) or not arms:
        raise ValueError(f"{path}: no [arms.NAME] tables; each needs trainer = 'evolve' or 'rl'")
    config["arms"] = {}
    for name, arm in arms.items():
        if not isinstance(arm, dict) or arm.get("trainer") not in TRAINERS:
            raise ValueError(f"{path}: arm {name!r} needs trainer = one of {list(TRAINERS)}")
        extra = sorted(set(arm) - {"trainer", "args"})
        if extra:
            raise ValueError(
                f"{path}: arm {name!r}: unknown key(s) {extra}; allowed: trainer, args"
            )
        args = arm.get("args", [])
        if not _KINDS["a list of strings"](args):
            raise ValueError(f"{path}: arm {name!r}: args must be a list of strings")
        config["arms"][name] = {"trainer": arm["trainer"], "args": list(args)}
    for source, settings in merged.items():
        unknown = [a for a in settings["run_arms"] if a not in config["arms"]]
        if unknown:
            raise ValueError(
                f"{path}: {source}run_arms names no arm {unknown}; the arms: {list(config['arms'])}"
            )
    if config["run_arms"]:
        config["arms"] = {a: config["arms"][a] for a in config["arms"] if a in config["run_arms"]}
    return config


def check_teams(config: dict) -> None:
    """Loads every team the measurements name and checks the trainers' extras, before
    any training: a typo found after an hour of training costs the hour."""
    from sos_soccer_env.rl.train_options import require_rl
    from sos_soccer_env.study.league import parse_participant
    from sos_soccer_env.teams.policies import load_policy

    specs = [*(("ladder", t) for t in config["ladder"]), ("reference", config["reference"]),
             *(("league_extra", t) for t in config["league_extra"]),
             ("behaviour_opponent", config["behaviour_opponent"])]  # fmt: skip
    for key, text in specs:
        name, spec = parse_participant(text)
        try:
            load_policy(spec)
        except OSError as err:  # the binding's FileNotFoundError names no filename
            file = spec.split(":", 1)[-1]
            raise ValueError(
                f"{key}: team {text!r}: cannot read {file}: {err.strerror or err}"
            ) from None
    if any(a["trainer"] == "rl" for a in config["arms"].values()):
        require_rl(command="an RL arm (sos-baselines train)")
    if any("mappo" in a["args"] for a in config["arms"].values()):
        try:
            import torchrl  # noqa: F401
        except ImportError:
            raise ValueError(
                "a MAPPO arm needs TorchRL (the 'rl' extra): "
                "pip install '.[rl]' in the sos-soccer checkout"
            ) from None


# -- 1. training --------------------------------------------------------------------------


def run_dir(out: Path, arm: str, seed: int) -> Path:
    return out / "runs" / f"{arm}-s{seed}"


def train_command(config: dict, arm: str, seed: int, out: Path) -> list[str]:
    """The trainer's command line for one arm and seed (a GA run with a checkpoint
    resumes it)."""
    spec = config["arms"][arm]
    run = run_dir(out, arm, seed)
    budget = str(config["budget_s"])
    common = ["--seed", str(seed), "--out", str(run), "--time-budget", budget]
    if spec["trainer"] == "evolve":
        evolve = [*python_module_command("sos_soccer_env.cli"), "train"]
        if (run / "checkpoint.json").exists():
            return [*evolve, "--resume", str(run), "--time-budget", budget, "--threads", "1", "-q"]
        return [*evolve, *spec["args"], *config["evolve_args"], *common,
                "--generations", "100000000", "--threads", "1", "--benchmark-interval", "0",
                "--hall-of-fame-interval", str(config["ga_hall_of_fame_interval"]),
                "--force", "-q"]  # fmt: skip
    baselines = [*python_module_command("sos_soccer_env.rl.baselines"), "train"]
    if (run / "resume.json").exists():  # cut short after an evaluation: go on from it
        return [*baselines, "--resume", str(run), "--time-budget", budget,
                "--timesteps", str(10**12), "--no-progress"]  # fmt: skip
    eval_opponents = ",".join([*config["ladder"], config["reference"]])
    return [*baselines, *spec["args"], *config["rl_args"], *common,
            "--timesteps", str(10**12), "--eval-every", str(config["rl_eval_every"]),
            "--eval-opponents", eval_opponents, "--eval-seeds", str(config["eval_seeds"]),
            "--threads", "1", "--no-progress"]  # fmt: skip


def _done_path(out: Path, arm: str, seed: int) -> Path:
    return run_dir(out, arm, seed) / "study-run.json"


def _spec_path(out: Path, arm: str, seed: int) -> Path:
    return run_dir(out, arm, seed) / "study-spec.json"


def run_spec(config: dict, arm: str) -> dict:
    """What a run was started with: a run of another spec in DIR is not this study's."""
    trainer = config["arms"][arm]["trainer"]
    extra = config["rl_args"] if trainer == "rl" else config["evolve_args"]
    return {
        "trainer": trainer,
        "args": [*config["arms"][arm]["args"], *extra],
        "budget_s": config["budget_s"],
    }


def check_runs(config: dict, out: Path) -> None:
    """Refuses a DIR whose runs were started with other settings (another budget, other
    flags, a quick study): their results would be mixed into this one."""
    for arm in config["arms"]:
        for seed in config["seeds"]:
            path = _spec_path(out, arm, seed)
            if not path.exists():
                continue
            started = json.loads(path.read_text())
            wanted = run_spec(config, arm)
            if started != wanted:
                raise ValueError(
                    f"{run_dir(out, arm, seed)} was started with {started}, this config "
                    f"asks for {wanted}: use another --out, or delete that run"
                )


def train_all(config: dict, out: Path, log=print) -> None:
    """Trains every (arm, seed) without a ``study-run.json``, ``parallel`` at a time, seed
    by seed (so a change in the machine's load falls on every arm alike)."""
    check_runs(config, out)
    todo = [(a, s) for s in config["seeds"] for a in config["arms"]
            if not _done_path(out, a, s).exists()]  # fmt: skip
    (out / "logs").mkdir(parents=True, exist_ok=True)
    running: list[tuple[str, int, subprocess.Popen, float, Any, list[str]]] = []
    # One thread a run for every trainer: torch's and the simulator's (rayon) pools.
    one_thread = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "RAYON_NUM_THREADS": "1"}
    env = {**os.environ, **one_thread}
    failures = []
    while todo or running:
        while todo and len(running) < config["parallel"]:
            arm, seed = todo.pop(0)
            run = run_dir(out, arm, seed)
            if (config["arms"][arm]["trainer"] == "rl" and run.exists()
                    and not (run / "resume.json").exists()):  # fmt: skip
                shutil.rmtree(run)  # cut short before its first evaluation: start again
            run.mkdir(parents=True, exist_ok=True)
            write_json(_spec_path(out, arm, seed), run_spec(config, arm))
            command = train_command(config, arm, seed, out)
            log_file = open(out / "logs" / f"{arm}-s{seed}.log", "a")
            log(f"sos-study: training {arm} seed {seed} ({config['budget_s']} s)")
            process = subprocess.Popen(command, stdout=log_file, stderr=subprocess.STDOUT, env=env)
            running.append((arm, seed, process, time.perf_counter(), log_file, command))
        time.sleep(0.2)
        for entry in list(running):
            arm, seed, process, started, log_file, command = entry
            if process.poll() is None:
                continue
            running.remove(entry)
            log_file.close()
            if process.returncode != 0:
                failures.append(
                    f"{arm} seed {seed} (exit {process.returncode}, "
                    f"see {out / 'logs' / f'{arm}-s{seed}.log'})"
                )
                continue
            record = {
                "arm": arm,
                "seed": seed,
                **run_spec(config, arm),
                "command": command[1:],  # the one launched (after python)
                "seconds": round(time.perf_counter() - started, 1),
            }
            write_json(_done_path(out, arm, seed), record)
    if failures:
        raise RuntimeError("training failed: " + "; ".join(failures))


# -- 2. progress --------------------------------------------------------------------------


def _opponents(config: dict) -> list[tuple[str, Any]]:
    from sos_soccer_env.study.league import parse_participant
    from sos_soccer_env.teams.policies import load_policy

    specs = [*config["ladder"], config["reference"]]
    return [(name, load_policy(spec)) for name, spec in map(parse_participant, specs)]


def _score(records: list[dict]) -> float:
    """Mean points by fitness over the opponents: the baselines' best-model rule."""
    return sum(r["fitness_win_rate"] + r["fitness_draw_rate"] / 2 for r in records) / len(records)


def ga_checkpoints(
    run: Path, points: int, at_most: tuple[float, ...] = (), at_most_s: tuple[float, ...] = ()
) -> list[dict]:
    """Hall-of-fame generations at about log-spaced player-steps (the first always), the
    last one at or below each of ``at_most`` player-steps and of ``at_most_s`` training
    seconds (the budgets where arms are compared), and the final champion
    (``champion.json``, the last generation's), each with its player-steps and training
    seconds from ``log.jsonl``."""
    log = [json.loads(line) for line in (run / "log.jsonl").read_text().splitlines() if line]
    by_generation = {g["generation"]: g for g in log}
    kept = sorted(int(p.stem.split("-")[1]) for p in (run / "hall_of_fame").glob("gen-*.json"))
    if not kept or not log:
        raise ValueError(f"{run}: no hall-of-fame champions or no log")
    steps = [by_generation[g]["games_total"] * PLAYER_STEPS_PER_GAME for g in kept]
    targets = np.geomspace(steps[0], steps[-1], points) if steps[-1] > steps[0] else [steps[0]]
    chosen = {kept[int(np.searchsorted(steps, t))] for t in targets} | {kept[0]}
    seconds = [by_generation[g]["wall_s"] for g in kept]
    for values, limits in ((steps, at_most), (seconds, at_most_s)):
        for limit in limits:
            below = [g for g, x in zip(kept, values) if x <= limit]
            if below:
                chosen.add(below[-1])

    def point(path: Path, g: int) -> dict:
        return {"path": str(path), "generation": g,
                "player_steps": by_generation[g]["games_total"] * PLAYER_STEPS_PER_GAME,
                "train_s": by_generation[g]["wall_s"]}  # fmt: skip

    last = log[-1]["generation"]
    chosen.discard(last)  # the final champion stands for it
    hall = run / "hall_of_fame"
    return [point(hall / f"gen-{g:06d}.json", g) for g in sorted(chosen)] + [
        point(run / "champion.json", last)
    ]


def run_progress(
    config: dict, out: Path, arm: str, seed: int, opponents, at_most: tuple[float, ...] = ()
) -> dict:
    """One run's evaluations (player-steps, train_s, a record per opponent) and its best
    team: the evaluated checkpoint with the highest score (the first of equals).
    ``at_most``: player-step budgets a GA run is also measured at (see ga_checkpoints),
    as it is at the config's ``compare_at_s`` training seconds."""
    from sos_soccer_env.rl.evaluation import EVAL_FIRST_SEED, against_opponents, read_curves
    from sos_soccer_env.teams.policies import load_policy

    run = run_dir(out, arm, seed)
    evaluations = []
    if config["arms"][arm]["trainer"] == "evolve":
        seeds = [EVAL_FIRST_SEED + i for i in range(config["eval_seeds"])]
        # The whole budget is the final champion, evaluated anyway.
        at_most_s = tuple(b for b in config["compare_at_s"] if b < config["budget_s"])
        for point in ga_checkpoints(run, config["ga_eval_points"], at_most, at_most_s):
            team = load_policy(f"evolved:{point['path']}")
            records = against_opponents(team, opponents, seeds, 300)
            evaluations.append(
                {**point, "spec": f"evolved:{point['path']}", "records": list(records.values())}
            )
    else:
        rows = read_curves(run / "curves.jsonl")
        # IPPO saves SB3 zips, MAPPO torch state dicts.
        zipped = (run / "best_model.zip").exists()
        best = f"ppo:{run / 'best_model.zip'}" if zipped else f"mappo:{run / 'best_model.pt'}"
        for t in dict.fromkeys(r["timesteps"] for r in rows):
            records = [r for r in rows if r["timesteps"] == t]
            evaluations.append(
                {"player_steps": 2 * t, "train_s": records[0]["train_s"], "records": records}
            )
    scores = [_score(e["records"]) for e in evaluations]
    best_index = int(np.argmax(scores))
    best_spec = (
        evaluations[best_index]["spec"] if config["arms"][arm]["trainer"] == "evolve" else best
    )
    return {
        "arm": arm,
        "seed": seed,
        "evaluations": evaluations,
        "best": best_spec,
        "best_at_player_steps": evaluations[best_index]["player_steps"],
        "best_score": scores[best_index],
        "final_player_steps": evaluations[-1]["player_steps"],
        "final_train_s": evaluations[-1]["train_s"],
    }


def evaluation_at(evaluations: list[dict], axis: str, x: float) -> dict | None:
    """The last evaluation at or before ``x`` on ``axis`` (None before the first)."""
    found = None
    for e in evaluations:
        if e[axis] > x:
            break
        found = e
    return found


def value_at(evaluations: list[dict], axis: str, x: float, opponent: str) -> float:
    """The win rate by fitness against ``opponent`` at the last evaluation at or before
    ``x`` on ``axis`` (nan before the first)."""
    e = evaluation_at(evaluations, axis, x)
    if e is None:
        return math.nan
    return next(r["fitness_win_rate"] for r in e["records"] if r["opponent"] == opponent)


def at_training_time(progress: dict, opponents: list[str], budgets, budget_s: float) -> dict:
    """Per budget (training seconds) and arm: the win rates at each run's last evaluation
    at or before it (mean and interval over the seeds) and the mean player-steps and
    training seconds there. A budget of ``budget_s`` is each run's last evaluation: the
    trainers play it as they stop, just past the budget (IPPO within a step, MAPPO and
    the GA after the update or generation under way)."""
    tables = {}
    for budget in budgets:
        x = math.inf if budget >= budget_s else budget
        arms = {}
        for arm, runs in progress.items():
            found = [evaluation_at(p["evaluations"], "train_s", x) for p in runs]
            row = {o: t_interval([value_at(p["evaluations"], "train_s", x, o) for p in runs])
                   for o in opponents}  # fmt: skip
            # Where the runs were read: an RL run evaluates every rl_eval_every timesteps,
            # a GA run keeps a champion every few generations, so the arms' readings
            # can lie some way before the budget.
            for key, axis, scale in (("player_steps_millions", "player_steps", 1e6),
                                     ("train_s", "train_s", 1.0)):  # fmt: skip
                row[key] = (math.nan if None in found
                            else float(np.mean([e[axis] for e in found])) / scale)  # fmt: skip
            arms[arm] = row
        tables[f"{budget:g}"] = arms
    return tables


def t_interval(values, bounds: tuple[float, float] = (0.0, 1.0)) -> tuple[float, float, float]:
    """Mean and 95% Student-t interval over the seeds, cut to ``bounds``; one seed: no
    width; nan where a seed has no value."""
    v = np.asarray([float(x) for x in values])
    if np.isnan(v).any():
        return math.nan, math.nan, math.nan
    m = float(v.mean())
    if len(v) < 2:
        return m, m, m
    half = _t95(len(v) - 1) * float(v.std(ddof=1)) / math.sqrt(len(v))
    return m, max(bounds[0], m - half), min(bounds[1], m + half)


def _t95(df: int) -> float:
    """Two-sided 95% Student-t quantile (numpy has none; the table for small df)."""
    table = {
        1: 12.706,
        2: 4.303,
        3: 3.182,
        4: 2.776,
        5: 2.571,
        6: 2.447,
        7: 2.365,
        8: 2.306,
        9: 2.262,
        10: 2.228,
        15: 2.131,
        20: 2.086,
        30: 2.042,
    }
    if df in table:
        return table[df]
    below = max(k for k in table if k < df) if df < 30 else 30
    return table[below] if df < 30 else 1.96 + 2.4 / df


def welch_interval(a, b) -> tuple[float, float, float]:
    """The difference of two arms' means over their seeds, ``mean(a) - mean(b)``, with a
    95% Welch interval (unequal variances; degrees of freedom rounded down); nan where a
    side has fewer than 2 seeds or a seed has no value."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if min(len(a), len(b)) < 2 or np.isnan(a).any() or np.isnan(b).any():
        return math.nan, math.nan, math.nan
    d = float(a.mean() - b.mean())
    va, vb = a.var(ddof=1) / len(a), b.var(ddof=1) / len(b)
    if va + vb == 0:
        return d, d, d
    df = (va + vb) ** 2 / (va**2 / (len(a) - 1) + vb**2 / (len(b) - 1))
    half = _t95(max(1, math.floor(df + 1e-9))) * math.sqrt(va + vb)
    return d, d - half, d + half


def league_differences(league_table: list[dict], arms: list[str], seeds: list[int]) -> dict:
    """Every pair of arms' difference in mean league points share over their seeds' best
    teams (``"a - b"``, in the config's order), with its Welch interval."""
    share = {row["name"]: row["points_share"] for row in league_table}
    by_arm = {arm: [share[f"{arm}-s{s}"] for s in seeds] for arm in arms}
    return {
        f"{a} - {b}": welch_interval(by_arm[a], by_arm[b])
        for i, a in enumerate(arms)
        for b in arms[i + 1 :]
    }


def curve_bands(progress: list[dict], axis: str, opponent: str, grid) -> dict:
    """Mean and interval over seeds at each grid point where every seed has a value: from
    the seeds' first evaluations to the first seed's last (no curve is carried on past
    the end of its run)."""
    mean, low, high, xs = [], [], [], []
    end = min(p["evaluations"][-1][axis] for p in progress)
    for x in grid:
        if x > end:
            break
        values = [value_at(p["evaluations"], axis, x, opponent) for p in progress]
        if any(math.isnan(v) for v in values):
            continue
        m, lo, hi = t_interval(values)
        xs.append(float(x))
        mean.append(m)
        low.append(lo)
        high.append(hi)
    return {"x": xs, "mean": _rounded(mean), "low": _rounded(low), "high": _rounded(high)}


def _rounded(values: list[float]) -> list[float]:
    return [round(v, 4) for v in values]


# -- 3., 4. league and behaviour ------------------------------------------------------------


def behaviour(config: dict, teams: list[str], opponent_spec: str) -> dict:
    """``teams`` (specs) against one opponent on the behaviour seeds, both sides: the mean
    guideline counts, goals and share of player time outside the lines per game, with
    intervals over the teams."""
    from sos_soccer_env.rl.evaluation import TRAIN_OPTIONS
    from sos_soccer_env.study.league import play_games
    from sos_soccer_env.teams.policies import load_policy

    first, n = config["behaviour_first_seed"], config["behaviour_seeds"]
    opponent = load_policy(opponent_spec)
    per_team = []
    for spec in teams:
        team = load_policy(spec)
        games = [(team, opponent, first + s) for s in range(n)]
        games += [(opponent, team, first + s) for s in range(n)]
        results = play_games(games, details=True, **TRAIN_OPTIONS)
        sums: dict[str, float] = {}
        for k, r in enumerate(results):
            me, them = (0, 1) if k < n else (1, 0)
            row = {
                **{f"counts.{key}": v for key, v in r["counts"][me].items()},
                "goals_for": r["score"][me],
                "goals_against": r["score"][them],
                "fitness_win": float(r["fitness"][me] > r["fitness"][them]),
                "outside_share": r["outside_share"][me],
            }
            for key, v in row.items():
                sums[key] = sums.get(key, 0.0) + v
        per_team.append({key: v / len(results) for key, v in sums.items()})
    summary = {}
    for key in per_team[0]:
        top = 1.0 if key in ("fitness_win", "outside_share") else math.inf  # shares
        m, lo, hi = t_interval([t[key] for t in per_team], bounds=(0.0, top))
        summary[key] = {"mean": m, "low": lo, "high": hi}
    return {"teams": teams, "per_team": per_team, "summary": summary}


def record_replay(home_spec: str, away_spec: str, seed: int, path: Path, meta: dict) -> Path:
    """One game (noise on, 1 m jitter) recorded through the ParallelEnv; returns the
    viewer's HTML file next to the replay."""
    from sos_soccer_env import _core
    from sos_soccer_env.envs.parallel import parallel_env
    from sos_soccer_env.media.replay import RecordReplay, load
    from sos_soccer_env.rl.evaluation import TRAIN_OPTIONS
    from sos_soccer_env.teams.policies import _reset, load_policy
    from sos_soccer_env.teams.threads import INFERENCE_THREADS, torch_threads

    home, away = load_policy(home_spec), load_policy(away_spec)
    home_seed, away_seed = _core.policy_seeds(seed)
    _reset(home, home_seed)
    _reset(away, away_seed)
    env = RecordReplay(parallel_env(**TRAIN_OPTIONS), path, meta=meta)
    obs, _ = env.reset(seed=seed)
    n = len(env.possible_agents) // 2
    names = env.possible_agents
    # One torch thread, as the league's games: torch's default count on a loaded machine
    # made an RL arm's replay take minutes (issue 37's 19.7 s against 0.42 s a game).
    with torch_threads(INFERENCE_THREADS):
        while env.agents:
            o = np.stack([obs[a] for a in names])
            actions = np.concatenate([home.act(o[:n]), away.act(o[n:])])
            obs, *_ = env.step({a: actions[i] for i, a in enumerate(names)})
    env.close()
    return load(path).write_html(path.with_name(path.name.split(".")[0] + ".html"))


# -- 5. figures and the report ----------------------------------------------------------------


def plot_curves(study: dict, path: Path) -> None:
    from sos_soccer_env.media.plots import _pyplot, _save

    plt = _pyplot()
    opponents = study["opponents"]
    axes_names = (
        ("player_steps", "player-steps (both teams, log scale)"),
        ("train_s", "training seconds"),
    )
    fig, axes = plt.subplots(2, len(opponents), figsize=(4 * len(opponents), 7), squeeze=False)
    for row, (axis, label) in enumerate(axes_names):
        for col, opponent in enumerate(opponents):
            ax = axes[row][col]
            for arm, bands in study["curves"].items():
                b = bands[axis][opponent]
                if not b["x"]:
                    continue
                line = ax.plot(b["x"], b["mean"], label=arm, drawstyle="steps-post")[0]
                ax.fill_between(
                    b["x"], b["low"], b["high"], step="post", alpha=0.2, color=line.get_color()
                )
            if axis == "player_steps":
                ax.set_xscale("log")
            else:  # the budgets the report's tables compare at
                for budget in study.get("equal_training_s", {}):
                    ax.axvline(float(budget), color="grey", linestyle=":", linewidth=1)
            ax.set_ylim(-0.02, 1.02)
            ax.set_xlabel(label)
            ax.grid(alpha=0.3)
            if col == 0:
                ax.set_ylabel("win rate by fitness")
            ax.set_title(f"against {opponent}")
    axes[0][0].legend(fontsize=8)
    fig.suptitle(
        f"mean over {len(study['seeds'])} seeds, 95% t bands; "
        f"{study['eval_games']} games an evaluation"
    )
    _save(fig, path)


def _ci(m: float, lo: float, hi: float, digits: int = 2, signed: bool = False) -> str:
    if math.isnan(m):
        return "-"  # a seed without an evaluation there
    f = f"{'+' if signed else ''}.{digits}f"
    return f"{m:{f}} [{lo:{f}}, {hi:{f}}]"


def report(study: dict) -> str:
    opponents = study["opponents"]
    lines = [
        "# Evolved against RL: the study's tables",
        "",
        f"Arms: {', '.join(study['arms'])}; seeds {study['seeds']}; "
        f"{study['budget_s']:g} training seconds a run, one thread each, {study['parallel']} "
        "runs at a time. Win rates by fitness (the paper's rule), mean over seeds with a "
        "95% t interval over seeds.",
        "",
        "## At the end of the budget (each run's last evaluation)",
        "",
        "| arm | player-steps (millions) | " + " | ".join(opponents) + " |",
        "|---|---|" + "---|" * len(opponents),
    ]
    for arm, table in study["final"].items():
        steps = table["player_steps_millions"]
        cells = [_ci(*table[o]) for o in opponents]
        lines.append(f"| {arm} | {steps:.1f} | " + " | ".join(cells) + " |")
    equal = study["equal_player_steps"]
    lines += [
        "",
        f"## At equal player-steps ({equal['player_steps'] / 1e6:.1f} million: the fewest "
        "any run reached)",
        "",
        "| arm | " + " | ".join(opponents) + " |",
        "|---|" + "---|" * len(opponents),
    ]
    for arm, table in equal["arms"].items():
        lines.append(f"| {arm} | " + " | ".join(_ci(*table[o]) for o in opponents) + " |")
    for budget, arms in study.get("equal_training_s", {}).items():
        which = (
            "each run's last evaluation, as at the end of the budget"
            if float(budget) >= study["budget_s"]
            else "each run's last evaluation at or before them"
        )
        lines += [
            "",
            f"## At {budget} training seconds ({which}; the mean player-steps and seconds "
            "where the runs were read)",
            "",
            "| arm | player-steps (millions) | training s | " + " | ".join(opponents) + " |",
            "|---|---|---|" + "---|" * len(opponents),
        ]
        for arm, table in arms.items():
            cells = [_ci(*table[o]) for o in opponents]
            steps, seconds = table["player_steps_millions"], table["train_s"]
            shown = "- | -" if math.isnan(steps) else f"{steps:.1f} | {seconds:.0f}"
            lines.append(f"| {arm} | {shown} | " + " | ".join(cells) + " |")
    lines += [
        "",
        f"## League of the best teams ({study['league']['games_played']} games, seeds "
        f"{study['league']['seeds'][0]}..{study['league']['seeds'][-1]}, both sides)",
        "",
        "Per arm (its seeds' best teams): points share and Bradley-Terry rating, mean over "
        "seeds with a 95% t interval; alpha-rank mass summed over the arm's teams.",
        "",
        "| arm | points share | rating | alpha-rank mass |",
        "|---|---|---|---|",
    ]
    for arm, row in study["league_by_arm"].items():
        lines.append(
            f"| {arm} | {_ci(*row['points_share'])} | {_ci(*row['rating'], digits=0)} | "
            f"{row['alpha_rank']:.3f} |"
        )
    differences = study.get("league_differences", {})
    if differences:
        lines += [
            "",
            "Differences of the arms' mean points share (95% Welch intervals over the seeds; "
            "resolved: the interval excludes 0):",
            "",
            "| arms | difference | resolved |",
            "|---|---|---|",
        ]
        for pair, (d, lo, hi) in differences.items():
            resolved = "-" if math.isnan(d) else ("yes" if lo > 0 or hi < 0 else "no")
            lines.append(f"| {pair} | {_ci(d, lo, hi, signed=True)} | {resolved} |")
    lines += ["", "The whole league: `league.md`.", ""]
    b = study["behaviour"]
    keys = [
        "goals_for",
        "goals_against",
        "fitness_win",
        "outside_share",
        "counts.ball_towards_goal",
        "counts.counted_kicks",
        "counts.near_ball",
        "counts.coverage",
    ]
    lines += [
        f"## Behaviour against {b['opponent']} ({b['games_a_team']} games a team, seeds "
        f"from {b['first_seed']}, both sides)",
        "",
        "Per game, mean over the arm's best teams with a 95% t interval: goals for and "
        "against, the share of games won by fitness, the share of player time outside the "
        "field lines, and the guideline counts (samples won; counted kicks at most 10).",
        "",
        "| arm | " + " | ".join(k.replace("counts.", "") for k in keys) + " | replay |",
        "|---|" + "---|" * (len(keys) + 1),
    ]
    for arm, row in b["arms"].items():
        cells = [_ci(row[k]["mean"], row[k]["low"], row[k]["high"]) for k in keys]
        lines.append(f"| {arm} | " + " | ".join(cells) + f" | [viewer]({b['replays'][arm]}) |")
    return "\n".join(lines) + "\n"


# -- the command ------------------------------------------------------------------------


def run_study(config: dict, out: Path, log=print) -> dict:
    from sos_soccer_env.study import league as league_module

    out.mkdir(parents=True, exist_ok=True)
    train_all(config, out, log)
    log("sos-study: evaluating the runs")
    opponents = _opponents(config)
    names = [name for name, _ in opponents]
    # The RL runs first: the GA runs are also measured at the fewest player-steps an RL
    # run reached, the budget where all arms are compared.
    by_trainer = {t: [a for a in config["arms"] if config["arms"][a]["trainer"] == t]
                  for t in TRAINERS}  # fmt: skip
    progress = {arm: [run_progress(config, out, arm, s, opponents) for s in config["seeds"]]
                for arm in by_trainer["rl"]}  # fmt: skip
    rl_finals = [p["final_player_steps"] for runs in progress.values() for p in runs]
    rl_end = (min(rl_finals),) if rl_finals else ()
    for arm in by_trainer["evolve"]:
        progress[arm] = [run_progress(config, out, arm, s, opponents, rl_end)
                         for s in config["seeds"]]  # fmt: skip
    progress = {arm: progress[arm] for arm in config["arms"]}  # the config's order
    end_steps = max(p["final_player_steps"] for runs in progress.values() for p in runs)
    # The log axis starts at the first evaluation after some training (an RL run's first
    # is at 0 steps; it holds until its second).
    start_steps = min(e["player_steps"] for runs in progress.values() for p in runs
                      for e in p["evaluations"] if e["player_steps"] > 0)  # fmt: skip
    step_grid = np.unique(np.geomspace(start_steps, end_steps, 300).round())
    time_grid = np.linspace(0, config["budget_s"] * 1.1, 200)
    curves = {
        arm: {
            "player_steps": {o: curve_bands(runs, "player_steps", o, step_grid) for o in names},
            "train_s": {o: curve_bands(runs, "train_s", o, time_grid) for o in names},
        }
        for arm, runs in progress.items()
    }
    final = {}
    for arm, runs in progress.items():
        final[arm] = {
            o: t_interval([value_at(p["evaluations"], "player_steps", math.inf, o) for p in runs])
            for o in names
        }
        final[arm]["player_steps_millions"] = (
            float(np.mean([p["final_player_steps"] for p in runs])) / 1e6
        )
    equal_steps = min(p["final_player_steps"] for runs in progress.values() for p in runs)
    equal = {
        "player_steps": equal_steps,
        "arms": {
            arm: {
                o: t_interval(
                    [value_at(p["evaluations"], "player_steps", equal_steps, o) for p in runs]
                )
                for o in names
            }
            for arm, runs in progress.items()
        },
    }

    equal_time = at_training_time(progress, names, config["compare_at_s"], config["budget_s"])

    # Every run's best team, copied out of the run (DIR/best/ is what to keep).
    (out / "best").mkdir(exist_ok=True)
    for arm, runs in progress.items():
        for p in runs:
            kind, path = p["best"].split(":", 1)
            kept = out / "best" / f"{arm}-s{p['seed']}{Path(path).suffix}"
            shutil.copyfile(path, kept)
            p["best"] = f"{kind}:{kept}"

    log("sos-study: the league")
    participants = [
        (f"{arm}-s{p['seed']}", p["best"]) for arm, runs in progress.items() for p in runs
    ]
    reference = league_module.parse_participant(config["reference"])
    participants += [(b, b) for b in LEAGUE_BOTS] + [reference]
    participants += [league_module.parse_participant(x) for x in config["league_extra"]]
    league = league_module.run_league(
        participants,
        seeds=config["league_seeds"],
        first_seed=config["league_first_seed"],
        alpha=100.0,
    )
    (out / "league.md").write_text(league_module.markdown(league))
    write_json(out / "league.json", league)
    try:
        league_module.plot(league, out / "league.png")
    except ImportError as err:
        log(f"sos-study: no league.png ({err})")
    rows = {r["name"]: r for r in league["table"]}
    league_by_arm = {}
    for arm, runs in progress.items():
        team_rows = [rows[f"{arm}-s{p['seed']}"] for p in runs]
        league_by_arm[arm] = {
            "points_share": t_interval([r["points_share"] for r in team_rows]),
            "rating": t_interval([r["rating"] for r in team_rows], bounds=(-math.inf, math.inf)),
            "alpha_rank": float(sum(r["alpha_rank"] for r in team_rows)),
        }

    differences = league_differences(league["table"], list(progress), config["seeds"])

    log("sos-study: behaviour and replays")
    opponent_spec = config["behaviour_opponent"]
    behaviour_arms, replays = {}, {}
    (out / "replays").mkdir(exist_ok=True)
    for arm, runs in progress.items():
        behaviour_arms[arm] = behaviour(config, [p["best"] for p in runs], opponent_spec)["summary"]
        html = record_replay(
            runs[0]["best"],
            opponent_spec,
            config["behaviour_first_seed"],
            out / "replays" / f"{arm}.json.gz",
            meta={"home": f"{arm}-s{runs[0]['seed']}", "away": opponent_spec},
        )
        replays[arm] = str(html.relative_to(out))
    study = {
        "arms": config["arms"],
        "seeds": config["seeds"],
        "budget_s": config["budget_s"],
        "parallel": config["parallel"],
        "opponents": names,
        "eval_games": 2 * config["eval_seeds"],
        "progress": progress,
        "curves": curves,
        "final": final,
        "equal_player_steps": equal,
        "equal_training_s": equal_time,
        "league_by_arm": league_by_arm,
        "league_differences": differences,
        "league": {"games_played": league["games_played"], "seeds": league["seeds"]},
        "behaviour": {
            "opponent": opponent_spec,
            "games_a_team": 2 * config["behaviour_seeds"],
            "first_seed": config["behaviour_first_seed"],
            "arms": behaviour_arms,
            "replays": replays,
        },
    }
    write_json(out / "study.json", study)
    (out / "report.md").write_text(report(study))
    try:
        plot_curves(study, out / "curves.png")
    except ImportError as err:
        log(f"sos-study: no curves.png ({err})")
    return study


def rewrite_report(config: dict, out: Path) -> dict:
    """Rewrite a measured study's report.md (and the league differences in its
    study.json) from DIR/study.json and DIR/league.json, training and measuring nothing:
    the tables of this version of the report for a study measured by an earlier one."""
    paths = {name: out / name for name in ("study.json", "league.json")}
    for path in paths.values():
        if not path.exists():
            raise ValueError(
                f"{path} not found: --report-only needs a measured study (run the study "
                "without it first)"
            )
    study = json.loads(paths["study.json"].read_text())
    league = json.loads(paths["league.json"].read_text())
    ran = {"arms": list(study["arms"]), "seeds": study["seeds"], "budget_s": study["budget_s"]}
    wanted = {"arms": list(config["arms"]), "seeds": config["seeds"],
              "budget_s": config["budget_s"]}  # fmt: skip
    if ran != wanted:
        raise ValueError(f"{out} holds a study of {ran}, not this config's {wanted}")
    study["league_differences"] = league_differences(league["table"], ran["arms"], ran["seeds"])
    write_json(paths["study.json"], study)
    write_text_atomic(out / "report.md", report(study))
    return study


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="sos-study",
        description="Evolved teams against RL baselines at equal budgets (docs/evolved-vs-rl.md)",
    )
    p.add_argument("config", help="the study's TOML file (docs/evolved-vs-rl/study.toml)")
    p.add_argument("--out", required=True, help="the study directory (runs, figures, report)")
    p.add_argument("--quick", action="store_true", help="apply the config's [quick] table (CI)")
    p.add_argument("--parallel", type=int, default=None, help="runs at a time (the config's)")
    p.add_argument(
        "--report-only",
        action="store_true",
        help="train and measure nothing: rewrite DIR's report.md from its study.json and "
        "league.json (a study measured by an earlier version)",
    )
    return p


@console.command("sos-study")
def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        config = load_config(args.config, quick=args.quick)
        if args.parallel is not None:
            if args.parallel < 1:
                raise ValueError(f"--parallel must be >= 1, got {args.parallel}")
            config["parallel"] = args.parallel
        if args.report_only:
            study = rewrite_report(config, Path(args.out))
        else:
            check_teams(config)
            study = run_study(config, Path(args.out), log=lambda m: print(m, file=sys.stderr))
    except (ValueError, RuntimeError) as err:
        print(f"sos-study: {err}", file=sys.stderr)
        return 2
    except OSError as err:
        print(f"sos-study: {err.filename}: {err.strerror}", file=sys.stderr)
        return 2
    print(f"sos-study: {Path(args.out) / 'report.md'} ({len(study['arms'])} arms)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

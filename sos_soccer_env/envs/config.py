"""Constructor options of the envs, checked before they reach the simulator.

The defaults live in one place, the Rust core (``MatchConfig``); this module
only checks the Python-side types and names so that a bad option gets a
``ValueError`` naming it and what is allowed.
"""

from __future__ import annotations

import json
import numbers
from typing import Any

import numpy as np

from sos_soccer_env import _core

DEFAULTS: dict[str, Any] = json.loads(_core.default_config_json())

#: Where the envs' defaults differ from the simulator's (the paper's game, SPEC 1
#: "Defaults"): each player's start spot is jittered by up to 1 m, so that
#: ``reset(seed=123)`` and ``reset(seed=124)`` start different games. The paper's
#: noiseless, jitter-free game is ``start_jitter=0.0``.
ENV_DEFAULTS: dict[str, Any] = {"start_jitter": 1.0}

#: Top-level options and the Python types they take.
_SCALARS: dict[str, tuple[type, ...]] = {
    "players_per_team": (numbers.Integral,),
    "max_cycles": (numbers.Integral,),
    "cycle_ms": (numbers.Integral,),
    "noise": (bool, np.bool_),
    "start_jitter": (numbers.Real,),
    "max_distance": (numbers.Real,),
    "normalize": (bool, np.bool_),
    "reward_mode": (str,),
}
_SECTIONS = ("field", "physics", "fitness", "shaping")
#: The scenario parts of a MatchConfig (docs/academy.md): the away team's size
#: (None: as many as home), the start positions and the episode rules. The
#: simulator checks their values; here only their names.
_SCENARIO_PARTS: dict[str, tuple[str, ...]] = {
    "away_players_per_team": (),
    "start": ("home", "away", "ball", "ball_jitter"),
    "episode": ("learner", "end_on_goal", "end_on_out", "end_on_lost"),
}
OPTIONS = tuple(_SCALARS) + _SECTIONS + tuple(_SCENARIO_PARTS)


def _section_kinds(default: Any) -> tuple[type, ...]:
    if isinstance(default, bool):
        return (bool, np.bool_)
    return (numbers.Integral,) if isinstance(default, int) else (numbers.Real,)


def _scalar(option: str, value: Any, kinds: tuple[type, ...]) -> Any:
    """``value`` as the plain Python bool, int, float or str that ``kinds`` allows
    (numpy scalars included), or a ValueError naming ``option``."""
    is_bool = isinstance(value, (bool, np.bool_))
    takes_bool = bool in kinds
    if not isinstance(value, kinds) or (is_bool and not takes_bool):
        allowed = " or ".join(
            {"Integral": "int", "Real": "float", "bool_": "numpy.bool_"}.get(k.__name__, k.__name__)
            for k in kinds
        )
        raise ValueError(
            f"option {option} must be {allowed}, got {value!r} ({type(value).__name__})"
        )
    if is_bool:
        return bool(value)
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        return float(value)
    return value


#: Seeds the envs take: what the match's 64-bit seed holds.
MAX_SEED = 2**64 - 1


def check_seed(seed: Any) -> int | None:
    """``seed`` as a Python int in 0..=2**64-1 (numpy integers too), or None; otherwise a
    ValueError naming ``seed`` (checked before anything is reset or reseeded)."""
    if seed is None:
        return None
    if isinstance(seed, numbers.Integral) and not isinstance(seed, (bool, np.bool_)):
        if 0 <= int(seed) <= MAX_SEED:
            return int(seed)
    raise ValueError(
        f"seed must be None or an int in 0..2**64-1, got {seed!r} ({type(seed).__name__})"
    )


def learner_success(config: dict[str, Any], score: Any) -> bool:
    """The learner (``episode.learner``, home by default) leads on goals in ``score``
    (home, away): a scenario's success when its episode ends."""
    learner = 1 if config.get("episode", {}).get("learner", "home") == "away" else 0
    return int(score[learner]) > int(score[1 - learner])


def team_sizes(config: dict[str, Any]) -> tuple[int, int]:
    """Players of home and away in ``config`` (away: ``away_players_per_team``, or as
    many as home)."""
    home = int(config["players_per_team"])
    away = config.get("away_players_per_team")
    return home, home if away is None else int(away)


def build_config(**options: Any) -> dict[str, Any]:
    """Returns the full, validated MatchConfig as a dict.

    Raises ValueError naming the option when a name is unknown, a type is
    wrong or a value is out of range.
    """
    config: dict[str, Any] = {}
    for name, value in options.items():
        if name in _SCALARS:
            config[name] = _scalar(repr(name), value, _SCALARS[name])
        elif name in _SECTIONS:
            if not isinstance(value, dict):
                raise ValueError(
                    f"option {name!r} must be a dict of {name} settings, got {value!r}"
                )
            unknown = sorted(set(value) - set(DEFAULTS[name]))
            if unknown:
                raise ValueError(
                    f"unknown {name} setting(s) {unknown}; allowed: {sorted(DEFAULTS[name])}"
                )
            # Typed like the defaults, numpy scalars as Python numbers (JSON has no float32).
            config[name] = {
                key: _scalar(f"{name}[{key!r}]", v, _section_kinds(DEFAULTS[name][key]))
                for key, v in value.items()
            }
        elif name in _SCENARIO_PARTS:
            config[name] = _scenario_part(name, value)
        else:
            raise ValueError(f"unknown option {name!r}; allowed: {', '.join(OPTIONS)}")
    if "reward_mode" in config and config["reward_mode"] not in ("fitness", "zero_sum", "goals"):
        raise ValueError(
            f"option 'reward_mode' must be one of 'fitness', 'zero_sum', 'goals', "
            f"got {config['reward_mode']!r}"
        )
    try:
        return json.loads(_core.validate_config_json(json.dumps(config)))
    except ValueError as err:
        raise ValueError(str(err)) from None


def _plain(value: Any) -> Any:
    """``value`` with numpy arrays and scalars as Python lists and numbers (for JSON)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


def _scenario_part(name: str, value: Any) -> Any:
    """A scenario part as plain data, its keys checked (the simulator checks the values)."""
    keys = _SCENARIO_PARTS[name]
    if not keys:
        if value is None:
            return None
        return _scalar(repr(name), value, (numbers.Integral,))
    if value is None and name == "start":
        return None
    if not isinstance(value, dict):
        raise ValueError(f"option {name!r} must be a dict with keys {list(keys)}, got {value!r}")
    unknown = sorted(set(value) - set(keys))
    if unknown:
        raise ValueError(f"unknown {name} setting(s) {unknown}; allowed: {sorted(keys)}")
    return _plain(value)


def scenario_names() -> list[str]:
    """The academy's scenarios, easiest first (docs/academy.md)."""
    return list(_core.scenario_names())


def get_scenario(name: str) -> dict[str, Any]:
    """One scenario as plain data: ``name``, ``summary``, ``opponent`` (a bot name),
    ``learner`` ("home" or "away") and ``config`` (its full MatchConfig)."""
    if not isinstance(name, str):
        raise ValueError(f"scenario must be a name (str), got {name!r}")
    try:
        s = json.loads(_core.scenario_json(name))
    except ValueError as err:
        raise ValueError(str(err)) from None
    s["learner"] = s["config"].get("episode", {}).get("learner", "home")
    return s


def build_env_config(scenario: str | None = None, **options: Any) -> dict[str, Any]:
    """``build_config`` with the envs' defaults (``ENV_DEFAULTS``) under the options; or,
    given a ``scenario`` name, the scenario's config (its own jitter) under them, each
    section option merged into the scenario's section."""
    if scenario is None:
        return build_config(**{**ENV_DEFAULTS, **options})
    base = get_scenario(scenario)["config"]
    for name, value in options.items():
        if name in _SECTIONS and isinstance(value, dict) and isinstance(base.get(name), dict):
            base[name] = {**base[name], **value}
        else:
            base[name] = value
    return build_config(**base)


def scoreboard(batch, index: int = 0) -> tuple[tuple[int, int], tuple[float, float], int]:
    """Match ``index``'s score (home, away), fitness (home, away) and cycles so far, as
    plain Python numbers: infos made of them compare with ``==`` (PettingZoo's and
    Gymnasium's determinism checks), and the agents of a step can share the tuples."""
    home, away, home_fitness, away_fitness, cycles = batch.scoreboard(index)
    return (int(home), int(away)), (float(home_fitness), float(away_fitness)), int(cycles)


def result_by_team(result_json: str) -> dict[str, Any]:
    """A game result from the core (score, fitness, counts as [home, away]) keyed by team:
    the summary ``result()`` and ``play_game`` return."""
    r = json.loads(result_json)
    return {
        "score": {"home": r["score"][0], "away": r["score"][1]},
        "fitness": {"home": r["fitness"][0], "away": r["fitness"][1]},
        "guidelines": {"home": r["counts"][0], "away": r["counts"][1]},
        "cycles": r["cycles"],
    }

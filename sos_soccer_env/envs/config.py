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
OPTIONS = tuple(_SCALARS) + _SECTIONS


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


def build_env_config(**options: Any) -> dict[str, Any]:
    """``build_config`` with the envs' defaults (``ENV_DEFAULTS``) under the options."""
    return build_config(**{**ENV_DEFAULTS, **options})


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

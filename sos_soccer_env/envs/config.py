"""Constructor options of the envs, checked before they reach the simulator.

The defaults live in one place, the Rust core (``MatchConfig``); this module
only checks the Python-side types and names so that a bad option gets a
``ValueError`` naming it and what is allowed.
"""

from __future__ import annotations

import json
import numbers
from typing import Any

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
    "noise": (bool,),
    "start_jitter": (numbers.Real,),
    "max_distance": (numbers.Real,),
    "normalize": (bool,),
    "reward_mode": (str,),
}
_SECTIONS = ("field", "physics", "fitness")
OPTIONS = tuple(_SCALARS) + _SECTIONS


def build_config(**options: Any) -> dict[str, Any]:
    """Returns the full, validated MatchConfig as a dict.

    Raises ValueError naming the option when a name is unknown, a type is
    wrong or a value is out of range.
    """
    config: dict[str, Any] = {}
    for name, value in options.items():
        if name in _SCALARS:
            kinds = _SCALARS[name]
            is_bool = isinstance(value, bool)
            if not isinstance(value, kinds) or (is_bool and bool not in kinds):
                allowed = " or ".join(k.__name__ for k in kinds).replace("Integral", "int")
                allowed = allowed.replace("Real", "float")
                raise ValueError(
                    f"option {name!r} must be {allowed}, got {value!r} ({type(value).__name__})"
                )
            if isinstance(value, numbers.Integral) and not is_bool:
                value = int(value)
            elif isinstance(value, numbers.Real) and not is_bool:
                value = float(value)
            config[name] = value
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
            config[name] = dict(value)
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

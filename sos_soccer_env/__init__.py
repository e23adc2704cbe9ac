"""sos-soccer: the robot soccer of "Evolutionary Methods in Self-organizing System Design".

``parallel_env()`` is the PettingZoo ParallelEnv (22 agents), ``env()`` the AEC
view, ``SoccerTeamEnv`` (gymnasium id ``sos_soccer_env/Team-v0``) one team
as a single Gymnasium agent against a built-in or given opponent. Each takes
``scenario=`` one of ``scenario_names()``, the academy's small games.
"""

from __future__ import annotations

from sos_soccer_env import console

# First: a command's Ctrl-C or missing dependency while these import is one line.
console.guard_startup()
try:
    import gymnasium
    import pettingzoo

    from sos_soccer_env import _core
    from sos_soccer_env.envs.config import get_scenario, scenario_names
    from sos_soccer_env.envs.parallel import SoccerParallelEnv, env, parallel_env, raw_env
    from sos_soccer_env.envs.spaces import ACTION_NAMES, OBS_NAMES
    from sos_soccer_env.envs.team import SoccerTeamEnv
    from sos_soccer_env.envs.vector import (
        SoccerAgentVectorEnv,
        SoccerVectorEnv,
        agent_vector_env,
        vector_env,
    )
    from sos_soccer_env.teams.bots import BOTS, ChaseBot, RandomBot, StillBot, make_bot
except ImportError as err:
    console.import_failed(err)
    raise

__version__ = _core.__version__

__all__ = [
    "ACTION_NAMES",
    "BOTS",
    "OBS_NAMES",
    "ChaseBot",
    "RandomBot",
    "SoccerAgentVectorEnv",
    "SoccerParallelEnv",
    "SoccerTeamEnv",
    "SoccerVectorEnv",
    "StillBot",
    "agent_vector_env",
    "env",
    "get_scenario",
    "make_bot",
    "parallel_env",
    "raw_env",
    "scenario_names",
    "vector_env",
]

PETTINGZOO_ID = "sos_soccer_env/soccer-v0"
GYMNASIUM_ID = "sos_soccer_env/Team-v0"


def _register() -> None:
    if PETTINGZOO_ID not in pettingzoo.parallel_registry:
        pettingzoo.register("parallel", PETTINGZOO_ID, entry_point="sos_soccer_env:parallel_env")
        pettingzoo.register("aec", PETTINGZOO_ID, entry_point="sos_soccer_env:env")
    if GYMNASIUM_ID not in gymnasium.registry:
        gymnasium.register(GYMNASIUM_ID, entry_point="sos_soccer_env.envs.team:SoccerTeamEnv")


_register()

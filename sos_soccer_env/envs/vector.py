"""Many matches stepped in one call: a Gymnasium 1.x style vector env.

Each sub-env is one whole match: observations ``(num_envs, players, 13)``,
actions ``(num_envs, players, 4)``, rewards ``(num_envs, players)``,
terminations and truncations ``(num_envs,)``. The matches play in Rust, in
parallel, with the GIL released, straight into preallocated arrays.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from sos_soccer_env import _core
from sos_soccer_env.envs import spaces as soccer_spaces
from sos_soccer_env.envs.config import build_config, check_seed
from sos_soccer_env.envs.guard import OneCallerAtATime

_MODES = {
    "next_step": AutoresetMode.NEXT_STEP,
    "same_step": AutoresetMode.SAME_STEP,
    AutoresetMode.NEXT_STEP: AutoresetMode.NEXT_STEP,
    AutoresetMode.SAME_STEP: AutoresetMode.SAME_STEP,
}


class SoccerVectorEnv(VectorEnv):
    """``num_envs`` matches of one config, stepped together.

    Autoreset follows Gymnasium 1.x (``metadata["autoreset_mode"]``):
    ``next_step`` (default) resets a finished match on the following step,
    ignoring its actions and returning its first observation with reward 0;
    ``same_step`` resets it at once and puts the last observation in
    ``infos["final_obs"]`` (mask ``infos["_final_obs"]``). A match's next game
    is seeded by a SplitMix64 step of its last seed, so a run is reproducible.

    When a game ends, ``infos["episode"]`` holds ``score`` and ``fitness``
    (num_envs, 2: home, away) and ``cycles``, masked by ``infos["_episode"]``.

    ``copy=True`` (default) returns fresh arrays; ``copy=False`` returns the
    env's own buffers, overwritten by the next step (fastest).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int,
        autoreset_mode: str | AutoresetMode = "next_step",
        copy: bool = True,
        **options: Any,
    ):
        if not isinstance(num_envs, int) or isinstance(num_envs, bool) or num_envs < 1:
            raise ValueError(f"num_envs must be an int >= 1, got {num_envs!r}")
        if autoreset_mode not in _MODES:
            raise ValueError(
                f"autoreset_mode {autoreset_mode!r} is not supported; "
                "allowed: 'next_step', 'same_step'"
            )
        self.autoreset_mode = _MODES[autoreset_mode]
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        self._mode = "next_step" if self.autoreset_mode == AutoresetMode.NEXT_STEP else "same_step"
        self.config = build_config(**options)
        self.num_envs = num_envs
        self.copy = copy
        self.render_mode = None
        n = self.config["players_per_team"]
        self.players_per_team = n
        players = 2 * n
        self.possible_agents = [f"home_{i}" for i in range(n)] + [f"away_{i}" for i in range(n)]
        normalize = self.config["normalize"]
        self.single_observation_space = soccer_spaces.observation_space(
            normalize, self.config["max_distance"], shape=(players,)
        )
        self.single_action_space = soccer_spaces.action_space(normalize, shape=(players,))
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._batch = _core.Batch(json.dumps(self.config), list(range(num_envs)))
        self._obs = np.zeros((num_envs, players, soccer_spaces.OBS_SIZE), np.float32)
        self._final_obs = np.zeros_like(self._obs)
        self._rewards = np.zeros((num_envs, players), np.float32)
        self._terminated = np.zeros(num_envs, bool)
        self._reset = np.zeros(num_envs, bool)
        self._truncated = np.zeros(num_envs, bool)
        self._started = False
        self._guard = OneCallerAtATime()

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None):
        """Resets every match. ``seed``: an int (match i gets seed + i), a list of one
        seed per match, or None (fresh seeds from the env's generator)."""
        with self._guard:
            return self._reset_locked(seed)

    def _reset_locked(self, seed: int | list[int] | None):
        if seed is None:
            seeds = [int(s) for s in np.random.default_rng().integers(0, 2**63, self.num_envs)]
        elif isinstance(seed, (list, tuple, np.ndarray)):
            seeds = [check_seed(s) for s in seed]
            if None in seeds:
                raise ValueError("seed list holds None: give one int seed per match")
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed list has {len(seeds)} seeds, expected {self.num_envs}")
        else:
            seeds = [check_seed(seed) + i for i in range(self.num_envs)]
        self._batch.reset([s & 0xFFFF_FFFF_FFFF_FFFF for s in seeds])
        self._batch.observations_into(self._obs)
        self._started = True
        return self._out(self._obs), {}

    def step(self, actions):
        with self._guard:
            return self._step_locked(actions)

    def _step_locked(self, actions):
        if not self._started:
            raise ValueError("step() called before reset(): call reset(seed=...) first")
        try:
            a = np.ascontiguousarray(actions, dtype=np.float32)
        except (TypeError, ValueError) as err:
            raise ValueError(f"actions are not a numeric array: {err}") from None
        if a.shape != self.action_space.shape:
            raise ValueError(
                f"actions have shape {a.shape}, expected {self.action_space.shape} "
                "(num_envs, players, 4)"
            )
        self._batch.step_autoreset(
            a,
            self._mode,
            self._obs,
            self._rewards,
            self._terminated,
            self._reset,
            self._final_obs,
        )
        infos: dict[str, Any] = {}
        if self._terminated.any():
            ended = np.flatnonzero(self._terminated)
            score = np.zeros((self.num_envs, 2), np.int64)
            fitness = np.zeros((self.num_envs, 2), np.float64)
            cycles = np.zeros(self.num_envs, np.int64)
            for i in ended:
                r = self._final_result(int(i))
                score[i], fitness[i], cycles[i] = r["score"], r["fitness"], r["cycles"]
            infos["episode"] = {"score": score, "fitness": fitness, "cycles": cycles}
            infos["_episode"] = self._terminated.copy()
            if self.autoreset_mode == AutoresetMode.SAME_STEP:
                infos["final_obs"] = self._final_obs.copy()
                infos["_final_obs"] = self._terminated.copy()
        return (
            self._out(self._obs),
            self._out(self._rewards),
            self._out(self._terminated),
            self._out(self._truncated),
            infos,
        )

    def _final_result(self, i: int) -> dict:
        # Kept in Rust, since under same_step the match has already been reset.
        return json.loads(self._batch.last_result_json(i))

    def _out(self, array: np.ndarray) -> np.ndarray:
        return array.copy() if self.copy else array

    def close_extras(self, **kwargs) -> None:
        pass


def vector_env(num_envs: int, **options: Any) -> SoccerVectorEnv:
    """``num_envs`` matches stepped together (see SoccerVectorEnv)."""
    return SoccerVectorEnv(num_envs, **options)

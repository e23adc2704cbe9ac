"""Many matches stepped in one call, in two views.

``SoccerVectorEnv`` (``vector_env``) is the multi-agent batch: each row is one
whole match, observations ``(num_envs, players, 13)``, actions ``(num_envs,
players, 4)``, rewards ``(num_envs, players)``, terminations and truncations
``(num_envs,)``. It follows Gymnasium 1.x's autoreset and ``reset_mask``, but it
is not a ``gymnasium.vector.VectorEnv``: a VectorEnv's reward is one number per
sub-env, and Gymnasium's vector wrappers (``RecordEpisodeStatistics``,
``NormalizeReward``, ...) rely on that, so they refuse this class with a
TypeError.

``SoccerAgentVectorEnv`` (``agent_vector_env``) is a true VectorEnv over the
same batch: every player of every match is one sub-env (``num_envs = matches x
players``), observation ``(13,)``, action ``(4,)``, reward a number. Gymnasium's
vector wrappers work on it.

The matches play in Rust, in parallel, with the GIL released, straight into
preallocated arrays. Both views pickle and deep-copy mid-game.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from sos_soccer_env import _core
from sos_soccer_env.envs import spaces as soccer_spaces
from sos_soccer_env.envs.config import build_env_config, check_seed, learner_success, team_sizes
from sos_soccer_env.envs.guard import OneCallerAtATime

_MODES = {
    "next_step": AutoresetMode.NEXT_STEP,
    "same_step": AutoresetMode.SAME_STEP,
    AutoresetMode.NEXT_STEP: AutoresetMode.NEXT_STEP,
    AutoresetMode.SAME_STEP: AutoresetMode.SAME_STEP,
}

_SEED_MASK = 0xFFFF_FFFF_FFFF_FFFF


def _actions_array(actions, shape: tuple[int, ...], layout: str) -> np.ndarray:
    """The actions as a C-contiguous float32 array of ``shape``, or a ValueError saying why."""
    try:
        a = np.ascontiguousarray(actions, dtype=np.float32)
    except (TypeError, ValueError) as err:
        raise ValueError(f"actions are not a numeric array: {err}") from None
    if a.shape != shape:
        raise ValueError(f"actions have shape {a.shape}, expected {shape} {layout}")
    return a


class SoccerVectorEnv:
    """``num_envs`` matches of one config, stepped together: the multi-agent batch.

    Autoreset follows Gymnasium 1.x (``metadata["autoreset_mode"]``):
    ``next_step`` (default) resets a finished match on the following step,
    ignoring its actions and returning its first observation with reward 0;
    ``same_step`` resets it at once and puts the last observation in
    ``infos["final_obs"]`` (mask ``infos["_final_obs"]``). A match's next game
    is seeded by a SplitMix64 step of its last seed, so a run is reproducible.

    When a game ends, ``infos["game"]`` holds ``score`` and ``fitness``
    (num_envs, 2: home, away) and ``cycles``, masked by ``infos["_game"]``
    (with a ``scenario``, also ``success``: the learner led on goals);
    ``last_result(i)`` has match i's last finished game with guideline counts.

    The options are the ParallelEnv's, with the same defaults (``start_jitter=1.0``).
    ``copy=True`` (default) returns fresh arrays; ``copy=False`` returns the
    env's own buffers, overwritten by the next step (fastest).

    Not a ``gymnasium.vector.VectorEnv`` (rewards are per player); for Gymnasium's
    vector wrappers use ``SoccerAgentVectorEnv``.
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
        self.config = build_env_config(**options)
        self.num_envs = num_envs
        self.copy = copy
        self.render_mode = None
        n, away = team_sizes(self.config)
        self.players_per_team = n
        #: Players of home and away (equal unless ``away_players_per_team`` is set).
        self.team_sizes = (n, away)
        #: The scenario's name, or None for a game built from options alone.
        self.scenario = options.get("scenario")
        players = n + away
        self.possible_agents = [f"home_{i}" for i in range(n)] + [
            f"away_{i}" for i in range(away)
        ]
        normalize = self.config["normalize"]
        self.single_observation_space = soccer_spaces.observation_space(
            normalize, self.config["max_distance"], shape=(players,)
        )
        self.single_action_space = soccer_spaces.action_space(normalize, shape=(players,))
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._batch = _core.Batch(json.dumps(self.config), list(range(num_envs)))
        self._rng = np.random.default_rng()
        self._obs = np.zeros((num_envs, players, soccer_spaces.OBS_SIZE), np.float32)
        self._final_obs = np.zeros_like(self._obs)
        self._rewards = np.zeros((num_envs, players), np.float32)
        self._terminated = np.zeros(num_envs, bool)
        self._reset = np.zeros(num_envs, bool)
        self._truncated = np.zeros(num_envs, bool)
        self._started = False
        self._guard = OneCallerAtATime()

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None):
        """Resets the matches. ``seed``: an int (match i gets seed + i; later unseeded
        resets draw from a generator seeded with it), a list of one seed per match, or
        None. ``options={"reset_mask": mask}`` (bool, num_envs) resets only the
        matches where mask is True; the others keep playing. A rejected call changes
        nothing, the seed generator included."""
        with self._guard:
            return self._reset_locked(seed, options)

    def _reset_locked(self, seed, options):
        mask = self._reset_mask(options)
        if mask is not None and not self._started:
            raise ValueError(
                "reset(options={'reset_mask': ...}) before the first full reset(): "
                "call reset() without a mask first"
            )
        if seed is None:
            seeds = [int(s) for s in self._rng.integers(0, 2**63, self.num_envs)]
        elif isinstance(seed, (list, tuple, np.ndarray)):
            seeds = [check_seed(s) for s in seed]
            if None in seeds:
                raise ValueError("seed list holds None: give one int seed per match")
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed list has {len(seeds)} seeds, expected {self.num_envs}")
        else:
            first = check_seed(seed)
            seeds = [first + i for i in range(self.num_envs)]
            # Only a valid seed reseeds the generator.
            self._rng = np.random.default_rng(first)
        if mask is None:
            self._batch.reset([s & _SEED_MASK for s in seeds])
        else:
            for i in np.flatnonzero(mask):
                self._batch.reset_one(int(i), seeds[i] & _SEED_MASK)
        self._batch.observations_into(self._obs)
        self._started = True
        return self._out(self._obs), {}

    def _reset_mask(self, options: dict | None) -> np.ndarray | None:
        if not options:
            return None
        unknown = sorted(set(options) - {"reset_mask"})
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; allowed: 'reset_mask'")
        mask = np.asarray(options["reset_mask"])
        if mask.dtype != np.bool_ or mask.shape != (self.num_envs,):
            raise ValueError(
                f"reset_mask must be a bool array of shape ({self.num_envs},), "
                f"got {mask.dtype} {mask.shape}"
            )
        return mask

    def step(self, actions):
        with self._guard:
            return self._step_locked(actions)

    def _step_locked(self, actions):
        if not self._started:
            raise ValueError("step() called before reset(): call reset(seed=...) first")
        a = _actions_array(actions, self.action_space.shape, "(num_envs, players, 4)")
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
                r = json.loads(self._batch.last_result_json(int(i)))
                score[i], fitness[i], cycles[i] = r["score"], r["fitness"], r["cycles"]
            infos["game"] = {"score": score, "fitness": fitness, "cycles": cycles}
            if self.scenario is not None:
                infos["game"]["success"] = np.array(
                    [learner_success(self.config, s) for s in score]
                ) & self._terminated
            infos["_game"] = self._terminated.copy()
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

    def last_result(self, index: int) -> dict[str, Any]:
        """Match ``index``'s most recently finished game: score, fitness, guideline
        counts (``counts``, home and away) and cycles."""
        return json.loads(self._batch.last_result_json(int(index)))

    def _out(self, array: np.ndarray) -> np.ndarray:
        return array.copy() if self.copy else array

    @property
    def unwrapped(self) -> SoccerVectorEnv:
        return self

    def close(self) -> None:
        pass

    def __enter__(self) -> SoccerVectorEnv:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"SoccerVectorEnv(num_envs={self.num_envs}, players={len(self.possible_agents)})"


class SoccerAgentVectorEnv(VectorEnv):
    """Every player of ``num_matches`` matches as one sub-env of a Gymnasium VectorEnv.

    ``num_envs = num_matches * players``; sub-env ``k`` is agent
    ``agent_names[k % players]`` of match ``k // players``. Observation (13,),
    action (4,), reward the player's reward of the cycle (one number), terminated
    at the final whistle (every player of a match together). Autoreset as in
    ``SoccerVectorEnv`` (``next_step`` default, ``same_step`` with
    ``infos["final_obs"]``). ``reset(options={"reset_mask": mask})`` takes a bool
    mask of num_envs that covers whole matches (a match's players reset together).

    Gymnasium's vector wrappers (``RecordEpisodeStatistics``, ``NormalizeReward``,
    ...) work on it; a player's episode is its match's game. Game results:
    ``matches.last_result(match)``.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_matches: int,
        autoreset_mode: str | AutoresetMode = "next_step",
        copy: bool = True,
        **options: Any,
    ):
        #: The multi-agent batch underneath (its own buffers, reshaped here).
        self.matches = SoccerVectorEnv(num_matches, autoreset_mode, copy=False, **options)
        self.autoreset_mode = self.matches.autoreset_mode
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        self.config = self.matches.config
        self.copy = copy
        self.render_mode = None
        self.num_matches = num_matches
        self.players = len(self.matches.possible_agents)
        self.agent_names = list(self.matches.possible_agents)
        self.num_envs = num_matches * self.players
        normalize = self.config["normalize"]
        self.single_observation_space = soccer_spaces.observation_space(
            normalize, self.config["max_distance"]
        )
        self.single_action_space = soccer_spaces.action_space(normalize)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None):
        """``seed``: an int (match i gets seed + i), one seed per match, or None."""
        if options and "reset_mask" in options:
            options = {**options, "reset_mask": self._match_mask(options["reset_mask"])}
        obs, _ = self.matches.reset(seed=seed, options=options)
        return self._out(obs.reshape(self.num_envs, -1)), {}

    def _match_mask(self, mask: Any) -> np.ndarray:
        m = np.asarray(mask)
        if m.dtype != np.bool_ or m.shape != (self.num_envs,):
            raise ValueError(
                f"reset_mask must be a bool array of shape ({self.num_envs},) "
                f"(matches x players), got {m.dtype} {m.shape}"
            )
        per_match = m.reshape(self.num_matches, self.players)
        split = np.flatnonzero(per_match.any(axis=1) != per_match.all(axis=1))
        if split.size:
            raise ValueError(
                f"reset_mask resets only some players of match {int(split[0])}: "
                f"the {self.players} players of a match (sub-envs "
                f"{int(split[0]) * self.players}..{(int(split[0]) + 1) * self.players - 1}) "
                "reset together"
            )
        return per_match[:, 0].copy()

    def step(self, actions):
        a = _actions_array(actions, self.action_space.shape, "(num_envs = matches x players, 4)")
        obs, rewards, terminated, truncated, match_infos = self.matches.step(
            a.reshape(self.num_matches, self.players, -1)
        )
        infos: dict[str, Any] = {}
        if "final_obs" in match_infos:
            infos["final_obs"] = match_infos["final_obs"].reshape(self.num_envs, -1)
            infos["_final_obs"] = np.repeat(match_infos["_final_obs"], self.players)
        return (
            self._out(obs.reshape(self.num_envs, -1)),
            self._out(rewards.reshape(self.num_envs)),
            np.repeat(terminated, self.players),
            np.repeat(truncated, self.players),
            infos,
        )

    def _out(self, array: np.ndarray) -> np.ndarray:
        return array.copy() if self.copy else array

    def close_extras(self, **kwargs) -> None:
        pass


def vector_env(num_envs: int, **options: Any) -> SoccerVectorEnv:
    """``num_envs`` matches stepped together: the multi-agent batch (see SoccerVectorEnv)."""
    return SoccerVectorEnv(num_envs, **options)


def agent_vector_env(num_matches: int, **options: Any) -> SoccerAgentVectorEnv:
    """Every player of ``num_matches`` matches as one sub-env of a Gymnasium VectorEnv
    (see SoccerAgentVectorEnv)."""
    return SoccerAgentVectorEnv(num_matches, **options)

"""One team as a single Gymnasium agent against a fixed opponent."""

from __future__ import annotations

import inspect
import json
from typing import Any

import gymnasium as gym
import numpy as np

from sos_soccer_env import _core
from sos_soccer_env.envs import render as soccer_render
from sos_soccer_env.envs import spaces as soccer_spaces
from sos_soccer_env.envs.config import (
    build_env_config,
    check_seed,
    get_scenario,
    learner_success,
    result_by_team,
    scoreboard,
    team_sizes,
)
from sos_soccer_env.envs.guard import OneCallerAtATime
from sos_soccer_env.teams.bots import BOTS, Bot, make_bot

TEAMS = ("home", "away")


class SoccerTeamEnv(gym.Env):
    """The learner controls all players of one team; ``opponent`` plays the other.

    Observation: (players, 13) float32, the team's players in order.
    Action: (players, 4) float32 (players: the team's size). Reward: the team's reward of the
    cycle (``reward_mode``), the same for every player, given once. The game
    ends (terminated) at the final whistle.

    ``opponent`` is a built-in bot name (``"still"``, ``"random"``, ``"chase"``)
    or any object with ``act(observations) -> actions`` on (players, 13) ->
    (players, 4) arrays in this env's units, and optionally ``reset()``.

    The options are the ParallelEnv's, with the same defaults (``start_jitter=1.0``:
    seeds matter; ``start_jitter=0.0`` is the paper's game). Infos hold numbers and
    arrays only, the same keys every step: ``team`` (0 home, 1 away), ``score``
    (int64, home and away), ``fitness`` (float64) and ``cycles``; ``result()`` has
    the full summary. The env pickles and deep-copies mid-game (a bot opponent
    included): the copy plays on the same game.

    ``scenario`` (docs/academy.md) plays one of ``scenario_names()``: the learner's
    team and the opponent default to the scenario's, the teams may differ in size,
    an early end terminates the episode and the infos add ``success`` (1 when the
    learner leads on goals).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 5}

    def __init__(
        self,
        opponent: Any = None,
        team: str | None = None,
        render_mode: str | None = None,
        **options: Any,
    ):
        soccer_render.check_render_mode(render_mode, self.metadata["render_modes"])
        #: The scenario's name, or None for a game built from options alone.
        self.scenario = options.get("scenario")
        if self.scenario is not None:
            played = get_scenario(self.scenario)
            opponent = played["opponent"] if opponent is None else opponent
            team = played["learner"] if team is None else team
        opponent = "chase" if opponent is None else opponent
        team = "home" if team is None else team
        if team not in TEAMS:
            raise ValueError(f"team must be 'home' or 'away', got {team!r}")
        self.render_mode = render_mode
        #: (width, height) of rendered frames; change it at any time.
        self.render_size = soccer_render.DEFAULT_SIZE
        self._window = None
        self._guard = OneCallerAtATime()
        self.config = build_env_config(**options)
        self.metadata = {
            **type(self).metadata,
            "render_fps": 1000 / self.config["cycle_ms"],
            "render_modes": soccer_render.available_render_modes(),
        }
        normalize = self.config["normalize"]
        if isinstance(opponent, str):
            opponent = make_bot(
                opponent,
                normalize=normalize,
                max_distance=self.config["max_distance"],
                config=self.config,
            )
        elif not callable(getattr(opponent, "act", None)):
            raise ValueError(
                f"opponent must be a bot name ({', '.join(map(repr, BOTS))}) or an object "
                f"with act(observations) -> actions, got {opponent!r}"
            )
        self.opponent = opponent
        self.team = team
        home, away = team_sizes(self.config)
        players = home + away
        #: Players of the learner's team and of the opponent's.
        mine, theirs = (home, away) if team == "home" else (away, home)
        self.players_per_team = mine
        self.opponent_players = theirs
        self._mine = slice(0, home) if team == "home" else slice(home, players)
        self._theirs = slice(home, players) if team == "home" else slice(0, home)
        self._batch = _core.Batch(json.dumps(self.config), [0])
        self.observation_space = soccer_spaces.observation_space(
            normalize, self.config["max_distance"], shape=(mine,)
        )
        self.action_space = soccer_spaces.action_space(normalize, shape=(mine,))
        self._actions = np.zeros((1, players, 4), dtype=np.float32)
        self._obs = np.zeros((1, players, soccer_spaces.OBS_SIZE), dtype=np.float32)
        self._rewards = np.zeros((1, players), dtype=np.float32)
        self._over = np.zeros(1, dtype=bool)
        self._started = False

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        with self._guard:
            return self._reset_locked(check_seed(seed))

    def _reset_locked(self, seed: int | None):
        super().reset(seed=seed)
        match_seed = int(self.np_random.integers(0, 2**63))
        self._batch.reset([match_seed])
        self._batch.observations_into(self._obs)
        self._over[0] = False
        opponent_seed = int(self.np_random.integers(0, 2**63))
        reset = getattr(self.opponent, "reset", None)
        if reset is not None:
            # Seed the opponent too when it takes a seed, so a seeded reset replays the game.
            if "seed" in inspect.signature(reset).parameters:
                reset(seed=opponent_seed)
            else:
                reset()
        self._started = True
        if self.render_mode == "human":
            self.render()
        return self._obs[0, self._mine].copy(), self._info()

    def step(self, action):
        with self._guard:
            return self._step_locked(action)

    def _step_locked(self, action):
        if not self._started:
            raise ValueError("step() called before reset(): call reset(seed=...) first")
        if self._over[0]:
            raise ValueError(
                f"the game is over ({self._ending()}): call reset() before stepping again"
            )
        n = self.players_per_team
        try:
            a = np.asarray(action, dtype=np.float32)
        except (TypeError, ValueError) as err:
            raise ValueError(f"action is not a ({n}, 4) array of numbers: {err}") from None
        if a.shape != (n, 4):
            raise ValueError(f"action has shape {a.shape}, expected ({n}, 4): one row per player")
        if not np.isfinite(a).all():
            # Checked before the opponent acts, so a rejected step changes nothing at all.
            player, index = (int(v[0]) for v in np.nonzero(~np.isfinite(a)))
            name = ("dash", "turn", "kick_power", "kick_direction")[index]
            raise ValueError(
                f"action of agent {self.team}_{player} index {index} ({name}) is "
                f"{'NaN' if np.isnan(a[player, index]) else a[player, index]}: "
                "actions must be finite numbers"
            )
        theirs = np.asarray(self.opponent.act(self._obs[0, self._theirs]), dtype=np.float32)
        m = self.opponent_players
        if theirs.shape != (m, 4):
            raise ValueError(
                f"opponent {self.opponent!r} returned shape {theirs.shape}, expected ({m}, 4)"
            )
        self._actions[0, self._mine] = a
        self._actions[0, self._theirs] = theirs
        obs = np.empty_like(self._obs)
        self._batch.step(self._actions, obs, self._rewards, self._over)
        self._obs = obs
        terminated = bool(self._over[0])
        reward = float(self._rewards[0, self._mine.start])
        info = self._info()
        if self.render_mode == "human":
            self.render()
        return obs[0, self._mine].copy(), reward, terminated, False, info

    def _ending(self) -> str:
        """How the last game ended: the final whistle, or a scenario's early end."""
        early = self._batch.early_end(0)
        return "final whistle" if early is None else f"ended early: {early}"

    def _info(self) -> dict[str, Any]:
        """Plain numbers and tuples, the same keys every step, the last included."""
        score, fitness, cycles = scoreboard(self._batch)
        info = {"team": TEAMS.index(self.team), "score": score, "fitness": fitness,
                "cycles": cycles}  # fmt: skip
        if self.scenario is not None:
            # The learner here is the team this env plays.
            learner = {**self.config, "episode": {"learner": self.team}}
            info["success"] = int(learner_success(learner, score))
        return info

    def result(self) -> dict[str, Any]:
        """Score, fitness and guideline counts of the game so far, by team (after the
        final whistle: of the finished game, until the next reset)."""
        return result_by_team(self._batch.result_json(0))

    def render(self, mode: str | None = None):
        """``rgb_array``: the whole field as uint8 (height, width, 3) of ``render_size``.
        ``human``: shows it in a pygame window and returns None. No render mode: None.
        ``mode`` is ignored (the env's ``render_mode`` decides), as in the ParallelEnv."""
        return soccer_render.render_env(self)

    def __getstate__(self) -> dict[str, Any]:
        # The match and a bot opponent pickle as plain data; a window does not travel.
        return {**self.__dict__, "_window": None}

    def close(self):
        if self._window is not None:
            self._window.close()
            self._window = None
        super().close()


__all__ = ["SoccerTeamEnv", "Bot"]

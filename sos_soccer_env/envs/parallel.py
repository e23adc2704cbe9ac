"""The PettingZoo ParallelEnv: 22 agents, one match, stepped in Rust."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
from gymnasium import spaces as gym_spaces
from pettingzoo import ParallelEnv
from pettingzoo.utils import BaseWrapper, OrderEnforcingWrapper, parallel_to_aec

from sos_soccer_env import _core
from sos_soccer_env.envs import render as soccer_render
from sos_soccer_env.envs import spaces as soccer_spaces
from sos_soccer_env.envs.config import (
    build_config,
    build_env_config,
    check_seed,
    learner_success,
    result_by_team,
    scoreboard,
    team_sizes,
)
from sos_soccer_env.envs.guard import OneCallerAtATime
from sos_soccer_env.teams.policies import Policy

#: Floats per player in ``state()``: x, y, vx, vy, body direction.
STATE_PER_PLAYER = 5


def check_action(agent: str, action: Any, finite: bool = True) -> np.ndarray:
    """One agent's action as float32 (4,), or a ValueError naming the agent and what is wrong.
    (The simulator checks finiteness itself; the AEC view checks it here, at once.)"""
    try:
        a = np.asarray(action, dtype=np.float32)
    except (TypeError, ValueError) as err:
        raise ValueError(
            f"action of agent {agent!r} is not 4 numbers "
            f"[dash, turn, kick_power, kick_direction]: {err}"
        ) from None
    if a.shape != (4,):
        raise ValueError(
            f"action of agent {agent!r} has shape {a.shape}, expected (4,): "
            "[dash, turn, kick_power, kick_direction]"
        )
    if finite and not np.isfinite(a).all():
        index = int(np.flatnonzero(~np.isfinite(a))[0])
        names = ("dash", "turn", "kick_power", "kick_direction")
        raise ValueError(
            f"action of agent {agent} index {index} ({names[index]}) is {_number(a[index])}: "
            "actions must be finite numbers"
        )
    return a


def _number(v: float) -> str:
    """A value as the simulator's messages write it (NaN, inf, -inf)."""
    return "NaN" if np.isnan(v) else str(v)


class SoccerParallelEnv(ParallelEnv):
    """The paper's robot soccer as a PettingZoo ParallelEnv.

    Agents ``home_0..home_{n-1}`` (attacking +x) and ``away_0..away_{n-1}``
    (attacking -x) each observe the 13 egocentric inputs of the paper's
    Table 1 and act with ``[dash, turn, kick_power, kick_direction]``.
    The game ends after ``max_cycles`` cycles (a termination: the match is
    over). Rewards follow ``reward_mode`` (docs/envs.md, "Rewards, termination, infos").

    Options other than ``render_mode`` go to the simulator's MatchConfig:
    ``max_cycles, players_per_team, normalize, reward_mode, noise,
    start_jitter, max_distance, cycle_ms`` and the sections ``field``,
    ``physics`` and ``fitness`` (dicts). Unlike the simulator, the env
    defaults to ``start_jitter=1.0`` so that seeds matter; ``start_jitter=0.0``
    is the paper's game.

    ``scenario`` (one of ``scenario_names()``, docs/academy.md) starts from that
    scenario's config instead (its team sizes, field, start, length and early
    ends; the other options change it). Its agents are ``home_0..`` and
    ``away_0..`` of each side's size; an early end (a goal, the ball out or
    lost) terminates every agent, and the infos add ``success`` (1 when the
    learner, ``env.learner``, leads on goals).

    Infos hold numbers and arrays only, the same keys every step (so that
    tensor libraries such as TorchRL can stack them): ``team`` (0 home, 1 away),
    ``score`` (int64, home and away), ``fitness`` (float64, home and away) and
    ``cycles``. The full summary with guideline counts is ``result()``, at any
    time and after the final whistle until the next reset.

    The env pickles and deep-copies with its match: a copy made mid-game plays
    on exactly as the original would.
    """

    metadata = {
        "name": "sos_soccer_v0",
        "render_modes": ["human", "rgb_array"],
        "render_fps": 5,
        "is_parallelizable": True,
    }

    def __init__(self, render_mode: str | None = None, **options: Any):
        soccer_render.check_render_mode(render_mode, self.metadata["render_modes"])
        self.render_mode = render_mode
        #: (width, height) of rendered frames; change it at any time.
        self.render_size = soccer_render.DEFAULT_SIZE
        self._window = None
        self._guard = OneCallerAtATime()
        #: The scenario's name, or None for a game built from options alone.
        self.scenario = options.get("scenario")
        self._build(build_env_config(**options))
        # Real-time playback follows the config's cycle length; "human" is listed
        # only where pygame is installed (see render.available_render_modes).
        self.metadata = {
            **type(self).metadata,
            "render_fps": 1000 / self.config["cycle_ms"],
            "render_modes": soccer_render.available_render_modes(),
        }
        self._rng = np.random.default_rng()
        self.agents: list[str] = []

    # -- construction ---------------------------------------------------------------

    def _build(self, config: dict[str, Any]) -> None:
        self.config = config
        n, away = team_sizes(config)
        self.players_per_team = n
        #: Players of home and away (equal unless ``away_players_per_team`` is set).
        self.team_sizes = (n, away)
        #: The side the learner plays (``episode.learner``): "home" unless a scenario says.
        self.learner = config.get("episode", {}).get("learner", "home")
        self.possible_agents = [f"home_{i}" for i in range(n)] + [
            f"away_{i}" for i in range(away)
        ]
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        # 0 home, 1 away: the team index of the simulator's results and events.
        self._team = {a: int(i >= n) for i, a in enumerate(self.possible_agents)}
        self._batch = _core.Batch(json.dumps(config), [0])
        normalize = config["normalize"]
        obs_space = soccer_spaces.observation_space(normalize, config["max_distance"])
        act_space = soccer_spaces.action_space(normalize)
        # One space object per agent, created once (seeding an agent's space is per agent).
        self.observation_spaces = {a: _copy_box(obs_space) for a in self.possible_agents}
        self.action_spaces = {a: _copy_box(act_space) for a in self.possible_agents}
        players = n + away
        self.state_space = gym_spaces.Box(
            -np.inf, np.inf, (players * STATE_PER_PLAYER + 4 + 3,), np.float32
        )
        self._actions = np.zeros((1, players, 4), dtype=np.float32)
        self._over = np.zeros(1, dtype=bool)
        self._obs = np.zeros((1, players, soccer_spaces.OBS_SIZE), dtype=np.float32)
        self._started = False

    @property
    def max_cycles(self) -> int:
        return self.config["max_cycles"]

    @max_cycles.setter
    def max_cycles(self, value: int) -> None:
        """Takes effect at the next reset. The spaces stay the same objects."""
        if value != self.config["max_cycles"]:
            spaces = (self.observation_spaces, self.action_spaces)
            self._build(build_config(**{**self.config, "max_cycles": value}))
            self.observation_spaces, self.action_spaces = spaces
            self.agents = []

    # -- spaces ---------------------------------------------------------------------

    # Plain lookups in the per-instance dicts (a functools.cache here would keep
    # every env ever asked alive, and go stale when the dicts are replaced).
    def observation_space(self, agent: str) -> gym_spaces.Box:
        return self.observation_spaces[self._check_agent(agent)]

    def action_space(self, agent: str) -> gym_spaces.Box:
        return self.action_spaces[self._check_agent(agent)]

    def _check_agent(self, agent: str) -> str:
        if agent not in self._index:
            raise ValueError(
                f"unknown agent {agent!r}; agents are {self.possible_agents[0]}..."
                f"{self.possible_agents[self.players_per_team - 1]} and "
                f"{self.possible_agents[self.players_per_team]}...{self.possible_agents[-1]}"
            )
        return agent

    # -- the game -------------------------------------------------------------------

    def reset(self, seed: int | None = None, options: dict | None = None):
        with self._guard:
            return self._reset_locked(check_seed(seed))

    def _reset_locked(self, seed: int | None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            match_seed = int(seed) & 0xFFFF_FFFF_FFFF_FFFF
        else:
            match_seed = int(self._rng.integers(0, 2**63))
        self._batch.reset([match_seed])
        self.seed_used = match_seed
        self.agents = list(self.possible_agents)
        self._started = True
        obs = np.empty((1, len(self.possible_agents), soccer_spaces.OBS_SIZE), dtype=np.float32)
        self._batch.observations_into(obs)
        if self.render_mode == "human":
            self.render()
        return self._obs_dict(obs[0]), self._infos(self.agents)

    def step(self, actions: dict[str, Any]):
        with self._guard:
            return self._step_locked(actions)

    def _step_locked(self, actions: dict[str, Any]):
        if not self._started:
            raise ValueError("step() called before reset(): call reset(seed=...) first")
        if not self.agents:
            raise ValueError(
                f"the game is over ({self._ending()}): call reset() before stepping again"
            )
        if not isinstance(actions, dict):
            raise ValueError(
                f"actions must be a dict of agent name -> action, got {type(actions).__name__}"
            )
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"actions missing for agent(s) {missing}; every live agent must act")
        if len(actions) != len(self.agents):
            for agent in actions:
                self._check_agent(agent)
        # While a game runs every agent is live, so the rows are the agents in order: one
        # conversion for all of them, and the per-agent checks only to name a bad one.
        try:
            stacked = np.asarray([actions[a] for a in self.agents], dtype=np.float32)
        except (TypeError, ValueError):
            stacked = None
        if stacked is None or stacked.shape != self._actions.shape[1:]:
            for agent in self.agents:
                check_action(agent, actions[agent], finite=False)
            raise ValueError(
                f"actions do not stack to {self._actions.shape[1:]}: give every agent 4 numbers"
            )
        self._actions[0] = stacked
        obs = np.empty((1, len(self.possible_agents), soccer_spaces.OBS_SIZE), dtype=np.float32)
        rewards = np.empty((1, len(self.possible_agents)), dtype=np.float32)
        self._batch.step(self._actions, obs, rewards, self._over)
        over = bool(self._over[0])
        obs_d = self._obs_dict(obs[0])
        rew_d = dict(zip(self.agents, rewards[0].tolist()))
        term_d = dict.fromkeys(self.agents, over)
        trunc_d = dict.fromkeys(self.agents, False)
        info_d = self._infos(self.agents)
        if over:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return obs_d, rew_d, term_d, trunc_d, info_d

    def _ending(self) -> str:
        """How the last game ended: the final whistle, or a scenario's early end."""
        early = self._batch.early_end(0)
        return "final whistle" if early is None else f"ended early: {early}"

    def _obs_dict(self, obs: np.ndarray) -> dict[str, np.ndarray]:
        return dict(zip(self.possible_agents, obs))

    def _infos(self, agents: list[str]) -> dict[str, dict[str, Any]]:
        """The infos of a step: plain numbers and tuples, the same keys every step, the
        last included. The agents of one step share its score and fitness tuples."""
        score, fitness, cycles = scoreboard(self._batch)
        if self.scenario is not None:
            success = int(learner_success(self.config, score))
            return {
                a: {"team": self._team[a], "score": score, "fitness": fitness,
                    "cycles": cycles, "success": success}  # fmt: skip
                for a in agents
            }
        return {
            a: {"team": self._team[a], "score": score, "fitness": fitness, "cycles": cycles}
            for a in agents
        }

    def result(self) -> dict[str, Any]:
        """Score, fitness and guideline counts of the game so far, by team (after the
        final whistle: of the finished game, until the next reset)."""
        return result_by_team(self._batch.result_json(0))

    def state(self) -> np.ndarray:
        """Global state: (x, y, vx, vy, dir) per player, ball (x, y, vx, vy), cycle, score."""
        players = len(self.possible_agents)
        out = np.empty(players * STATE_PER_PLAYER + 4, dtype=np.float32)
        self._batch.state_into(0, out)
        score, _, cycles = scoreboard(self._batch)
        tail = np.array([cycles, score[0], score[1]], dtype=np.float32)
        return np.concatenate([out, tail])

    def physical_state(self) -> dict[str, Any]:
        """The match state as plain data: players (pos, vel, dir), ball, cycle, score."""
        return json.loads(self._batch.state_json(0))

    def render(self, mode: str | None = None):
        """``rgb_array``: the current frame, uint8 (height, width, 3) of ``render_size``.
        ``human``: shows it in a pygame window and returns None. No render mode: None.
        ``mode`` is ignored (the env's ``render_mode`` decides): RLlib's
        ``ParallelPettingZooEnv`` passes one, as the old Gym API did."""
        return soccer_render.render_env(self)

    def __getstate__(self) -> dict[str, Any]:
        # The match pickles as plain data (_core.Batch), so a copy goes on with the
        # same game; a pygame window does not travel (the copy opens its own).
        return {**self.__dict__, "_window": None}

    def close(self) -> None:
        if self._window is not None:
            self._window.close()
            self._window = None


def _copy_box(box: gym_spaces.Box) -> gym_spaces.Box:
    return gym_spaces.Box(box.low.copy(), box.high.copy(), box.shape, box.dtype)


def parallel_env(render_mode: str | None = None, **options: Any) -> SoccerParallelEnv:
    """The ParallelEnv (see SoccerParallelEnv for the options; ``scenario="3v1-keeper"``
    plays a scenario of docs/academy.md)."""
    return SoccerParallelEnv(render_mode=render_mode, **options)


def raw_env(render_mode: str | None = None, **options: Any):
    """The AEC view of the same game: agents act in turn, the match steps once all have acted."""
    return parallel_to_aec(parallel_env(render_mode=render_mode, **options))


class CheckedAECWrapper(BaseWrapper):
    """Checks each agent's action when it is given, so a bad action is a ValueError at
    once (not when the cycle's last agent acts) and the game goes on after it."""

    def __init__(self, env):
        super().__init__(env)
        self._guard = OneCallerAtATime()
        # The turn state lives in the innermost AEC env (parallel_to_aec's); reading it
        # there skips a __getattr__ chain per attribute through each wrapper.
        inner = env
        while isinstance(inner, BaseWrapper):
            inner = inner.env
        self._turns = inner

    def reset(self, seed: int | None = None, options: dict | None = None):
        with self._guard:
            super().reset(seed=check_seed(seed), options=options)

    def step(self, action):
        with self._guard:
            turns = self._turns
            try:
                agent = turns.agent_selection
            except AttributeError:  # before reset: PettingZoo's own error
                return super().step(action)
            live = not (turns.terminations.get(agent) or turns.truncations.get(agent))
            if live:
                if action is None:
                    raise ValueError(
                        f"action of agent {agent!r} is None, but {agent} is still playing: "
                        "give 4 numbers [dash, turn, kick_power, kick_direction] "
                        "(None is only for agents that are done)"
                    )
                action = check_action(agent, action)
            super().step(action)


def env(render_mode: str | None = None, **options: Any):
    """The AEC env: PettingZoo's order-enforcing wrapper plus per-action checks."""
    aec = raw_env(render_mode=render_mode, **options)
    # parallel_to_aec already returns an OrderEnforcingWrapper; do not wrap twice.
    aec = aec if isinstance(aec, OrderEnforcingWrapper) else OrderEnforcingWrapper(aec)
    return CheckedAECWrapper(aec)


def play_game(home: Policy, away: Policy, seed: int = 0, **options) -> dict:
    """Plays one game between two policies through the simulator's one game loop (the
    trainer's and ``sos-evolve play``'s); returns the game's summary (team "home",
    score, fitness, guidelines, cycles, by team). ``options`` are the env options, with
    the simulator's defaults (the paper's game: no start jitter, unlike the envs); the
    policies are reset with the seeds ``_core.policy_seeds(seed)`` (home, away)."""
    config = build_env_config(**options) if "scenario" in options else build_config(**options)
    played = _core.play_game(_rust_team(home), _rust_team(away), int(seed), json.dumps(config))
    return {"team": "home", **result_by_team(played)}


def _rust_team(policy: Policy):
    """A built-in team's Rust object, which the loop runs without a Python call a cycle."""
    rust = getattr(policy, "rust_team", None)
    return (rust() if callable(rust) else None) or policy

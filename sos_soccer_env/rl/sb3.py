"""Stable-Baselines3 views of the game (needs the ``rl`` extra).

``SharedTeamVecEnv(num_matches, opponent=...)``: parameter sharing over one
team. Every learner player of every match is one SB3 sub-env (observation
``(13,)``, action ``(4,)``), so a batch is ``num_matches * players`` rows; the
matches play together in Rust (``_core.Batch``), the opponent's actions of
all matches are computed in one go (``PolicyBatch``: one forward of a PPO
model over every match, one Rust network per match for an evolved team).

``picklable_parallel_env(**options)``: the PettingZoo ParallelEnv in a form
SuperSuit can copy, for the standard route::

    import supersuit as ss
    env = picklable_parallel_env(normalize=True)
    vec = ss.pettingzoo_env_to_vec_env_v1(env)
    vec = ss.concat_vec_envs_v1(vec, 4, num_cpus=0, base_class="stable_baselines3")
    vec.venv.reset(seed=0)          # not PPO(seed=...): see supersuit_vec_env
    PPO("MlpPolicy", vec).learn(10_000)

SuperSuit's ``concat_vec_envs_v1`` copies the env with ``cloudpickle``; the
plain ``parallel_env()`` holds a Rust ``_core.Batch``, which cannot be
pickled, so the copy fails with ``TypeError: cannot pickle
'sos_soccer_env._core.Batch' object``. The env returned here pickles to its
config and unpickles as a fresh env of the same config (not mid-game), which
is all SuperSuit needs.
"""

from __future__ import annotations

import copy
import json
import time
from types import MappingProxyType
from typing import Any

import numpy as np

try:
    from stable_baselines3.common.vec_env import VecEnv, VecMonitor
except ImportError as err:  # pragma: no cover - exercised without the extra
    raise ImportError(
        "sos_soccer_env.sb3 needs the 'rl' extra (stable-baselines3, torch): "
        "pip install '.[rl]' in the sos-soccer checkout"
    ) from err

from sos_soccer_env import _core
from sos_soccer_env.envs import spaces as soccer_spaces
from sos_soccer_env.envs.config import build_config, build_env_config, team_sizes
from sos_soccer_env.envs.parallel import SoccerParallelEnv
from sos_soccer_env.teams.policies import PolicyBatch, load_policy

SIDES = ("home", "away", "both")
#: What the final whistle is to a learner: the end of the task (``termination``, as the
#: game's SPEC 4 says), or a time limit (``truncation``): the learners' clock-blind
#: policies play as if the game went on, so their value targets bootstrap the final
#: observation's value (Pardo et al. 2018, "Time Limits in Reinforcement Learning").
WHISTLES = ("termination", "truncation")


class OpponentPool:
    """Opponents to sample from, one per game: the self-play pool of snapshots.

    ``add(policy)`` appends a snapshot; with ``max_size`` the oldest ones are
    dropped, but the first (the initial policy) stays when ``keep_first``.
    ``sample(rng)`` draws uniformly.
    """

    def __init__(self, policies=(), max_size: int | None = None, keep_first: bool = True):
        self.policies: list = []
        self.max_size = max_size
        self.keep_first = keep_first
        for p in policies:
            self.add(p)

    def add(self, policy) -> None:
        self.policies.append(policy)
        if self.max_size is not None and len(self.policies) > self.max_size:
            del self.policies[1 if self.keep_first and self.max_size > 1 else 0]

    def sample(self, rng: np.random.Generator):
        if not self.policies:
            raise ValueError("the opponent pool is empty: add() a policy first")
        return self.policies[int(rng.integers(len(self.policies)))]

    def __len__(self) -> int:
        return len(self.policies)


#: The info of a sub-env whose game goes on (read-only: copy it to add keys).
_NO_INFO = MappingProxyType({})


class SharedTeamVecEnv(VecEnv):
    """One learned team against a fixed opponent (or a pool), players as SB3 sub-envs.

    ``num_matches`` matches of one config; sub-env ``k`` is player ``k % players``
    of the learner's team in match ``k // players``. Observations ``(num_envs, 13)``,
    actions ``(num_envs, 4)``, rewards ``(num_envs,)``: each player's reward of the
    cycle (``reward_mode``, shaped by the ``fitness`` weights you pass), the same for
    the players of one team. A game ends for all its players at once (``dones``),
    the match is reset at once and ``infos[k]["terminal_observation"]`` holds the
    player's last observation; the info of a match's player 0 also has ``game``:
    ``goals_for, goals_against, fitness_for, fitness_against, cycles``.
    ``whistle``: ``termination`` (the game's own semantics, SPEC 4:
    ``infos[k]["TimeLimit.truncated"]`` is False) or ``truncation`` (True, so SB3's
    PPO bootstraps the value of the terminal observation); ``final_observations()``
    and ``final_states()`` give the last step's end before the autoreset either way.

    ``opponent``: a bot name, ``evolved:PATH``, ``ppo:PATH``, a policy object (in this
    env's units), an ``OpponentPool`` (a new draw for every game) or an
    ``rl.opponents.OpponentSchedule`` (a draw for every game, and each game's result
    recorded with it; the game info then names the ``opponent``). ``learner_side``:
    ``home``, ``away`` or ``both`` (even matches home, odd away). ``seed``: match i's
    first game has seed + i, later games follow by the Rust batch's seed sequence.
    Options go to the MatchConfig; ``normalize`` defaults to True here (for learning).
    ``scenario=`` (docs/academy.md) plays a scenario: its teams may differ in size
    (``learner_side`` then ``home`` or ``away``, ``players_per_team`` the learner's
    team), and an early end is a termination, never a truncation.
    """

    def __init__(
        self,
        num_matches: int,
        opponent: Any = "chase",
        learner_side: str = "home",
        seed: int | None = None,
        whistle: str = "termination",
        **options: Any,
    ):
        if not isinstance(num_matches, int) or isinstance(num_matches, bool) or num_matches < 1:
            raise ValueError(f"num_matches must be an int >= 1, got {num_matches!r}")
        if learner_side not in SIDES:
            raise ValueError(f"learner_side must be one of {SIDES}, got {learner_side!r}")
        if whistle not in WHISTLES:
            raise ValueError(f"whistle must be one of {WHISTLES}, got {whistle!r}")
        self.whistle = whistle
        options.setdefault("normalize", True)
        scenario = "scenario" in options
        self.config = build_env_config(**options) if scenario else build_config(**options)
        sizes = team_sizes(self.config)
        #: Players of home and away (equal unless a scenario or option says otherwise).
        self.team_sizes = sizes
        if sizes[0] != sizes[1] and learner_side == "both":
            raise ValueError(
                f"learner_side 'both' needs teams of one size, but this game is "
                f"{sizes[0]} v {sizes[1]}: choose 'home' or 'away'"
            )
        learner = 1 if learner_side == "away" else 0
        n = sizes[learner]
        #: Players of the learner's team, and of the opponent's.
        self.players_per_team = n
        self.opponent_players = sizes[1 - learner]
        players = sum(sizes)
        self._equal = sizes[0] == sizes[1]
        # Each team's players in a per-player array (home first).
        self._slices = (slice(0, sizes[0]), slice(sizes[0], players))
        self.num_matches = num_matches
        self.learner_side = learner_side
        normalize = self.config["normalize"]
        self.opponent = self._as_opponent(opponent)
        obs_space = soccer_spaces.observation_space(normalize, self.config["max_distance"])
        act_space = soccer_spaces.action_space(normalize)
        self.render_mode = None
        super().__init__(num_matches * n, obs_space, act_space)
        home = np.array(
            [learner_side == "home" or (learner_side == "both" and i % 2 == 0)
             for i in range(num_matches)]
        )  # fmt: skip
        self.learner_is_home = home
        # Each match's learner team (0 home, 1 away): its players are the (match, team)
        # block of a (M, 2, n, ...) view of any per-player array (``_teams``), a gather
        # of M contiguous blocks, about 8 times faster than an (M, n) fancy index.
        self._matches = np.arange(num_matches)
        self._learner_team = np.where(home, 0, 1)
        self._batch = _core.Batch(json.dumps(self.config), list(range(num_matches)))
        self._obs = np.zeros((num_matches, players, soccer_spaces.OBS_SIZE), np.float32)
        self._final_obs = np.zeros_like(self._obs)
        self._rewards = np.zeros((num_matches, players), np.float32)
        self._terminated = np.zeros(num_matches, bool)
        self._reset_flags = np.zeros(num_matches, bool)
        self._full_actions = np.zeros((num_matches, players, 4), np.float32)
        self._opponents = PolicyBatch(num_matches)
        self._drawn: list = [None] * num_matches  # each match's OpponentSchedule draw
        self._raw_state = np.zeros((num_matches, players * 5 + 4), np.float32)
        # The raw state at the last step's end, before the autoreset (final_states).
        self._raw_final_state = np.zeros_like(self._raw_state)
        self._cycles = np.zeros(num_matches, np.int64)
        self._final_cycles = np.zeros(num_matches, np.int64)
        #: Learner player-steps so far (num_envs a step).
        self.steps = 0
        #: Wall time spent in step() (the simulator and the opponents), for benchmarks.
        self.step_seconds = 0.0
        self._rng = np.random.default_rng(seed)
        self._seeds = [seed] + [None] * (self.num_envs - 1) if seed is not None else self._seeds
        self._actions: np.ndarray | None = None
        self._started = False
        #: Finished games (learner's view), for callbacks and logging.
        self.games_played = 0

    # -- opponents ---------------------------------------------------------------------

    def _as_opponent(self, opponent):
        if isinstance(opponent, str):
            return load_policy(opponent, self.opponent_players, normalize=self.config["normalize"])
        if isinstance(opponent, OpponentPool) or any(
            callable(getattr(opponent, method, None)) for method in ("act", "draw")
        ):
            return opponent
        raise ValueError(
            "opponent must be a policy spec (still, random, chase, evolved:PATH, ppo:PATH), "
            "an object with act(observations) -> actions, an OpponentPool or an "
            f"OpponentSchedule; got {opponent!r}"
        )

    def set_opponent(self, opponent) -> None:
        """A new opponent (spec, policy or pool) from each match's next game on."""
        self.opponent = self._as_opponent(opponent)

    def _start_game(self, i: int) -> None:
        opp = self.opponent
        if callable(getattr(opp, "draw", None)):  # an OpponentSchedule: record the draw
            self._drawn[i] = opp.draw(self._rng)
            opp = self._drawn[i].policy
        elif isinstance(opp, OpponentPool):
            opp = opp.sample(self._rng)
        self._opponents.assign(i, opp, seed=int(self._rng.integers(0, 2**63)))

    # -- VecEnv ------------------------------------------------------------------------

    def seed(self, seed: int | None = None):
        """Seeds the next reset: match i's game gets seed + i."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        self._seeds = [seed] + [None] * (self.num_envs - 1)
        return [None if seed is None else seed + i for i in range(self.num_matches)]

    def reset(self):
        base = self._seeds[0]
        if base is None:
            seeds = [int(s) for s in self._rng.integers(0, 2**63, self.num_matches)]
        else:
            seeds = [(int(base) + i) & 0xFFFF_FFFF_FFFF_FFFF for i in range(self.num_matches)]
        self._batch.reset(seeds)
        self._batch.observations_into(self._obs)
        self._cycles[:] = 0
        for i in range(self.num_matches):
            self._start_game(i)
        self._reset_seeds()
        self._reset_options()
        self._started = True
        return self._learner(self._obs)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        start = time.perf_counter()
        try:
            return self._step_wait()
        finally:
            self.step_seconds += time.perf_counter() - start

    def _step_wait(self):
        if not self._started:
            raise ValueError("step() called before reset(): call reset() first")
        m, n = self.num_matches, self.players_per_team
        try:
            a = np.asarray(self._actions, dtype=np.float32)
        except (TypeError, ValueError) as err:
            raise ValueError(f"actions are not a numeric array: {err}") from None
        if a.shape != (self.num_envs, 4):
            raise ValueError(
                f"actions have shape {a.shape}, expected ({self.num_envs}, 4): "
                "one row per learner player (num_matches * players)"
            )
        theirs = self._opponents.act(self._teams(self._obs, learner=False))
        if self._equal:
            full = self._full_actions.reshape(m, 2, n, 4)
            full[self._matches, self._learner_team] = a.reshape(m, n, 4)
            full[self._matches, 1 - self._learner_team] = theirs
        else:  # one learner side for every match (checked in __init__)
            team = int(self._learner_team[0])
            self._full_actions[:, self._slices[team]] = a.reshape(m, n, 4)
            self._full_actions[:, self._slices[1 - team]] = theirs
        ending = self._cycles + 1 >= self.config["max_cycles"]
        if ending.any():
            # The whistle's state is gone after the autoreset: a copy of the batch plays
            # the same cycle (a game is a pure function of its state and the actions)
            # without one. Once a game, so about 1/300 of the steps.
            whistle = copy.copy(self._batch)
            whistle.step(self._full_actions, np.empty_like(self._obs),
                         np.empty_like(self._rewards), np.empty_like(self._terminated))  # fmt: skip
            whistle.states_into(self._raw_final_state)
        self._batch.step_autoreset(
            self._full_actions,
            "same_step",
            self._obs,
            self._rewards,
            self._terminated,
            self._reset_flags,
            self._final_obs,
        )
        self.steps += self.num_envs
        self._final_cycles = self._cycles + 1
        self._cycles = np.where(self._terminated, 0, self._cycles + 1)
        #: Matches whose game a scenario's rule ended before the whistle this step: a
        #: termination even when the whistle is a truncation.
        self.early_ended = self._terminated & (self._final_cycles < self.config["max_cycles"])
        obs = self._learner(self._obs)
        rewards = self._teams(self._rewards).reshape(-1)
        dones = np.repeat(self._terminated, n)
        # A player whose game goes on has nothing to report: one shared read-only empty
        # mapping (making 1 408 dicts a step cost 0.1 ms); finished games get dicts.
        infos: list = [_NO_INFO] * self.num_envs
        for i in np.flatnonzero(self._terminated):
            i = int(i)
            team = self._learner_team[i]
            final = self._final_obs[i, self._slices[team]]
            truncated = self.whistle == "truncation" and not self.early_ended[i]
            for j in range(n):
                infos[i * n + j] = {
                    "terminal_observation": final[j].copy(),
                    "TimeLimit.truncated": truncated,
                }
            game = self._game_info(i)
            if self._drawn[i] is not None:
                game["opponent"] = self._drawn[i].name
                self.opponent.record(
                    self._drawn[i], game["goals_for"], game["goals_against"], self.steps,
                    fitness=(game["fitness_for"], game["fitness_against"]),
                )  # fmt: skip
            infos[i * n]["game"] = game
            self.games_played += 1
            self._start_game(i)
        return obs, rewards, dones, infos

    def _game_info(self, i: int) -> dict[str, Any]:
        r = json.loads(self._batch.last_result_json(i))
        me, them = (0, 1) if self.learner_is_home[i] else (1, 0)
        return {
            "goals_for": r["score"][me],
            "goals_against": r["score"][them],
            "fitness_for": r["fitness"][me],
            "fitness_against": r["fitness"][them],
            "cycles": r["cycles"],
        }

    # -- the game state, for a centralized critic --------------------------------------

    @property
    def state_size(self) -> int:
        """Length of a row of ``states()``: 6 per player, 4 for the ball, 1 for the clock."""
        return sum(self.team_sizes) * 6 + 4 + 1

    def states(self) -> np.ndarray:
        """``(num_matches, state_size)`` float32: each match's state seen from the
        learner's side (the learner attacks +x; its players first), scaled to about
        [-1, 1]: per player x / half length, y / half width, velocity / player top
        speed, cos and sin of the heading; the ball's x, y and velocity / ball top
        speed; the fraction of the game played."""
        self._batch.states_into(self._raw_state)
        return self._state_rows(self._raw_state, self._cycles)

    def final_states(self) -> np.ndarray:
        """``states()`` at the end of the last step, before the autoreset: where a game
        ended, its state at the whistle (clock 1), elsewhere the current state. What a
        critic bootstraps from when the whistle is a time limit, as SB3 does from
        ``terminal_observation``."""
        self._batch.states_into(self._raw_state)
        ended = self._terminated[:, None]
        raw = np.where(ended, self._raw_final_state, self._raw_state)
        return self._state_rows(raw, np.where(self._terminated, self._final_cycles, self._cycles))

    def final_observations(self) -> np.ndarray:
        """The learner's observations at the end of the last step, ``(num_envs, 13)``: a
        finished game's last observation (``infos[k]["terminal_observation"]``), the
        current one elsewhere."""
        raw = np.where(self._terminated[:, None, None], self._final_obs, self._obs)
        return self._learner(raw)

    def _state_rows(self, raw: np.ndarray, cycles: np.ndarray) -> np.ndarray:
        m, p = self.num_matches, sum(self.team_sizes)
        players = raw[:, : p * 5].reshape(m, p, 5).astype(np.float64)
        ball = raw[:, p * 5 :].astype(np.float64)
        away = ~self.learner_is_home
        # Mirror the away learner's matches through the centre spot: it attacks +x too.
        players[away, :, :4] *= -1.0
        players[away, :, 4] += 180.0
        ball[away] *= -1.0
        players = np.concatenate([self._teams(players), self._teams(players, learner=False)],
                                 axis=1)  # fmt: skip
        field, physics = self.config["field"], self.config["physics"]
        half_l, half_w = field["length"] / 2, field["width"] / 2
        heading = np.radians(players[..., 4])
        per_player = np.stack(
            [players[..., 0] / half_l, players[..., 1] / half_w,
             players[..., 2] / physics["player_speed_max"],
             players[..., 3] / physics["player_speed_max"],
             np.cos(heading), np.sin(heading)],
            axis=-1,
        )  # fmt: skip
        ball_row = np.stack(
            [ball[:, 0] / half_l, ball[:, 1] / half_w,
             ball[:, 2] / physics["ball_speed_max"], ball[:, 3] / physics["ball_speed_max"]],
            axis=-1,
        )  # fmt: skip
        clock = (cycles / self.config["max_cycles"])[:, None]
        return np.concatenate([per_player.reshape(m, -1), ball_row, clock], axis=1).astype(
            np.float32
        )

    def _learner(self, obs: np.ndarray) -> np.ndarray:
        return self._teams(obs).reshape(self.num_envs, -1)

    def _teams(self, array: np.ndarray, learner: bool = True) -> np.ndarray:
        """``array`` (M, 2n, ...) by player -> a copy of (M, n, ...): each match's learner
        players (or its opponent's)."""
        m, n = self.num_matches, self.players_per_team
        team = self._learner_team if learner else 1 - self._learner_team
        if not self._equal:  # one learner side for every match (checked in __init__)
            return array[:, self._slices[int(team[0])]].copy()
        return array.reshape(m, 2, n, *array.shape[2:])[self._matches, team]

    def close(self) -> None:
        pass

    def _indices(self, indices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [getattr(self, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs):
        result = getattr(self, method_name)(*method_args, **method_kwargs)
        return [result] * len(self._indices(indices))

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False] * len(self._indices(indices))


class SharedTeamVecMonitor(VecMonitor):
    """SB3's ``VecMonitor`` (each sub-env's episode return and length in
    ``info["episode"]`` at its end) with its per-step loop over every sub-env done
    by numpy: with 1 408 sub-envs (128 matches of 11 players) the loop cost about a
    tenth of a rollout. The same infos as ``VecMonitor`` (tested)."""

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        self.episode_returns += rewards
        self.episode_lengths += 1
        done = np.flatnonzero(dones)
        if len(done) == 0:
            return obs, rewards, dones, infos
        infos = list(infos)
        elapsed = round(time.time() - self.t_start, 6)
        for i in done:
            info = dict(infos[i])
            episode = {"r": self.episode_returns[i], "l": self.episode_lengths[i], "t": elapsed}
            for key in self.info_keywords:
                episode[key] = info[key]
            info["episode"] = episode
            infos[i] = info
            if self.results_writer:
                self.results_writer.write_row(episode)
        self.episode_count += len(done)
        self.episode_returns[done] = 0
        self.episode_lengths[done] = 0
        return obs, rewards, dones, infos


def _rebuild_parallel(render_mode, config, scenario=None):
    env = PicklableParallelEnv(render_mode=render_mode, **config)
    env.scenario = scenario  # the config is the scenario's already; its infos add success
    return env


class PicklableParallelEnv(SoccerParallelEnv):
    """``SoccerParallelEnv`` that pickles to its config (a copy is a fresh, un-reset env)."""

    def __reduce__(self):
        return (_rebuild_parallel, (self.render_mode, dict(self.config), self.scenario))


def picklable_parallel_env(render_mode: str | None = None, **options: Any) -> PicklableParallelEnv:
    """The ParallelEnv for SuperSuit's vector wrappers (see the module docstring)."""
    return PicklableParallelEnv(render_mode=render_mode, **options)


def supersuit_vec_env(num_copies: int = 1, seed: int | None = None, **options: Any):
    """The standard PettingZoo -> SuperSuit -> SB3 route, all 22 agents as sub-envs of
    one shared policy (``num_copies`` matches, ``22 * num_copies`` sub-envs).

    With ``seed``, copy i's first game has seed + i (later games follow from it). Do not
    pass ``seed=`` to the SB3 algorithm: it calls ``VecEnv.seed()``, which SuperSuit
    3.11's ``ConcatVecEnv`` lacks (AttributeError); seed torch and numpy with
    ``stable_baselines3.common.utils.set_random_seed`` instead."""
    import supersuit as ss

    options.setdefault("normalize", True)
    vec = ss.pettingzoo_env_to_vec_env_v1(picklable_parallel_env(**options))
    vec = ss.concat_vec_envs_v1(vec, num_copies, num_cpus=0, base_class="stable_baselines3")
    if seed is not None:
        vec.venv.reset(seed=seed)
    return vec


__all__ = [
    "OpponentPool",
    "PicklableParallelEnv",
    "SharedTeamVecEnv",
    "picklable_parallel_env",
    "supersuit_vec_env",
]

"""Built-in opponents: the scripted teams of the bot ladder, run in Rust.

The bots are the simulator's own (``rust/core/src/bots.rs``), the very code
``sos-evolve train --opponents`` and the league play against; this module
only converts units. Weakest first, as measured in docs/bot-ladder.md's league:

- ``still``: stands still and never kicks.
- ``random``: uniform random actions over the raw bounds (its own seeded stream).
- ``chase``: every player runs at the ball and kicks it at the opponent goal.
- ``passing``: two players press; the ball carrier shoots from 30 m, passes
  to the most advanced teammate with a free lane, or dribbles.
- ``positional``: a 1-4-4-2 that shifts with the ball; the three nearest
  outfield players press; a player with the ball aims its kick exactly.

Every bot follows the policy protocol of this package: ``reset(seed)``
before a game, ``act(observations)`` maps a (players, 13) array to a
(players, 4) array, in the units of the env it plays in (raw, or normalized
when the env was built with ``normalize=True``). They read only the 13
inputs of their own players, as every learner does.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import numpy as np

from sos_soccer_env import _core

BOTS: tuple[str, ...] = tuple(_core.BOT_NAMES)


class Bot:
    """One scripted team by name (one of ``BOTS``) for the games of ``config``
    (the env options: field, physics and team size matter to ``positional``
    and ``passing``)."""

    def __init__(
        self,
        name: str,
        normalize: bool = False,
        max_distance: float = 140.0,
        seed: int | None = None,
        config: Mapping[str, Any] | None = None,
    ):
        if name not in BOTS:
            raise ValueError(f"unknown bot {name!r}; built-in bots: {', '.join(BOTS)}")
        self.name = name
        self.normalize = normalize
        self.max_distance = max_distance
        self.seed = seed
        self.config = dict(config or {})
        self._team = self._build(self.config.get("players_per_team", 11))
        self.reset(seed)

    #: Still and chase treat every row alike, so one call may act for many
    #: matches; the others see their whole team (or keep a random stream).
    @property
    def stateless(self) -> bool:
        return self.name in ("still", "chase")

    def _build(self, players: int):
        options = {k: v for k, v in self.config.items() if k in _MATCH_KEYS}
        options["players_per_team"] = int(players)
        options["normalize"] = False
        options["max_distance"] = float(self.max_distance)
        return _core.ScriptedTeam(self.name, json.dumps(options))

    def reset(self, seed: int | None = None) -> None:
        """Seeds the random bot's stream (a fresh random one without a seed)."""
        if seed is None:
            seed = int(np.random.SeedSequence().generate_state(1, np.uint64)[0])
        self._team.reset(int(seed) & 0xFFFF_FFFF_FFFF_FFFF)

    def act(self, observations: np.ndarray) -> np.ndarray:
        obs = np.ascontiguousarray(observations, dtype=np.float32)
        if obs.ndim != 2 or obs.shape[1] != _core.OBS_SIZE:
            raise ValueError(
                f"observations have shape {obs.shape}, expected (players, {_core.OBS_SIZE})"
            )
        if self.normalize:
            obs = _core.denormalize_observation(obs, float(self.max_distance))
        if obs.shape[0] != self._team.players and not self.stateless:
            self._team = self._build(obs.shape[0])
        raw = self._team.act(obs)
        return _core.normalize_action(raw) if self.normalize else raw

    def rust_team(self):
        """The Rust team itself, when it plays in raw units (for ``play_game``)."""
        return None if self.normalize else self._team

    def clone(self) -> Bot:
        """The same bot with its own state (one per match of a batch)."""
        copy = object.__new__(type(self))
        Bot.__init__(copy, self.name, self.normalize, self.max_distance, self.seed, self.config)
        return copy

    def __repr__(self) -> str:
        return f"Bot({self.name!r}, normalize={self.normalize})"


# The match options a bot's game shares with it (not rewards or render settings).
_MATCH_KEYS = ("players_per_team", "field", "physics", "max_distance")


class StillBot(Bot):
    """Stands still and never kicks."""

    def __init__(self, normalize=False, max_distance=140.0, seed=None, config=None):
        super().__init__("still", normalize, max_distance, seed, config)


class RandomBot(Bot):
    """Uniform random raw actions."""

    def __init__(self, normalize=False, max_distance=140.0, seed=None, config=None):
        super().__init__("random", normalize, max_distance, seed, config)


class ChaseBot(Bot):
    """Every player runs at the ball and kicks it at the opponent goal."""

    def __init__(self, normalize=False, max_distance=140.0, seed=None, config=None):
        super().__init__("chase", normalize, max_distance, seed, config)


def make_bot(
    name: str,
    normalize: bool = False,
    max_distance: float = 140.0,
    seed: int | None = None,
    config: Mapping[str, Any] | None = None,
) -> Bot:
    """A built-in bot by name: one of ``BOTS``."""
    return Bot(name, normalize=normalize, max_distance=max_distance, seed=seed, config=config)

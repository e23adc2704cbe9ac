"""Built-in opponents: scripted teams that act on the same 13 inputs.

Every bot follows the policy protocol of this package: ``reset()`` before a
game, ``act(observations)`` maps a (players, 13) array to a (players, 4)
array, in the units of the env it plays in (raw, or normalized when the env
was built with ``normalize=True``).
"""

from __future__ import annotations

import numpy as np

from sos_soccer_env import _core

BOTS = ("still", "random", "chase")

_RAW_ACTION_LOW = np.array([lo for lo, _ in _core.RAW_ACTION_BOUNDS], dtype=np.float32)
_RAW_ACTION_HIGH = np.array([hi for _, hi in _core.RAW_ACTION_BOUNDS], dtype=np.float32)


class Bot:
    """Base of the scripted bots: converts units so each bot thinks in raw units."""

    name = "bot"

    def __init__(
        self, normalize: bool = False, max_distance: float = 140.0, seed: int | None = None
    ):
        self.normalize = normalize
        self.max_distance = max_distance
        self.seed = seed
        self.rng = np.random.default_rng(seed)

    def reset(self, seed: int | None = None) -> None:
        if seed is not None:
            self.rng = np.random.default_rng(seed)

    def act(self, observations: np.ndarray) -> np.ndarray:
        obs = np.asarray(observations, dtype=np.float32)
        if self.normalize:
            obs = _core.denormalize_observation(obs, float(self.max_distance))
        raw = self.act_raw(obs).astype(np.float32)
        return _core.normalize_action(raw) if self.normalize else raw

    def act_raw(self, obs: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}(normalize={self.normalize})"


class StillBot(Bot):
    """Stands still and never kicks."""

    name = "still"

    def act_raw(self, obs: np.ndarray) -> np.ndarray:
        return np.zeros((obs.shape[0], 4), dtype=np.float32)


class RandomBot(Bot):
    """Uniform random raw actions."""

    name = "random"

    def act_raw(self, obs: np.ndarray) -> np.ndarray:
        return self.rng.uniform(_RAW_ACTION_LOW, _RAW_ACTION_HIGH, (obs.shape[0], 4))


class ChaseBot(Bot):
    """Every player runs at the ball and kicks it at the opponent goal."""

    name = "chase"

    def act_raw(self, obs: np.ndarray) -> np.ndarray:
        ball_dir = obs[:, 1]
        goal_dir = obs[:, 12]
        act = np.empty((obs.shape[0], 4), dtype=np.float32)
        # Turn to the ball; dash hard once roughly facing it.
        act[:, 1] = ball_dir
        act[:, 0] = np.where(np.abs(ball_dir) < 45.0, 100.0, 20.0)
        act[:, 2] = 100.0
        # The kick direction is relative to the body after this cycle's turn.
        act[:, 3] = (goal_dir - ball_dir + 180.0) % 360.0 - 180.0
        return act


def make_bot(name: str, normalize: bool = False, max_distance: float = 140.0, seed=None) -> Bot:
    """A built-in bot by name: one of ``BOTS``."""
    classes = {"still": StillBot, "random": RandomBot, "chase": ChaseBot}
    if name not in classes:
        raise ValueError(f"unknown bot {name!r}; built-in bots: {', '.join(BOTS)}")
    return classes[name](normalize=normalize, max_distance=max_distance, seed=seed)

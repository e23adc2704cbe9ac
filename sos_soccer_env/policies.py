"""Policies: one small protocol for evolved teams, built-in bots and learned models.

A policy controls one team::

    policy.reset(seed=None)            # before each game: clears recurrent state
    actions = policy.act(observations) # (players, 13) -> (players, 4), the env's units

``EvolvedTeam.load("champion.json")`` runs the genome's recurrent network in
Rust (one state per player, no Python loop over neurons) and plays exactly the
game ``sos-evolve play`` plays. ``load_policy("chase" | "still" | "random" |
"evolved:PATH")`` builds any of them from a short spec.
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np

from sos_soccer_env import _core
from sos_soccer_env import spaces as soccer_spaces
from sos_soccer_env.bots import BOTS, make_bot


@runtime_checkable
class Policy(Protocol):
    """What the envs, the league and the baselines accept as a team's controller."""

    def reset(self, seed: int | None = None) -> None: ...

    def act(self, observations: np.ndarray) -> np.ndarray: ...


class EvolvedTeam:
    """A team evolved by ``sos-evolve``: the paper's recurrent network, one state per player.

    The network plays in the paper's raw units; with ``normalize=True`` the
    policy converts the env's normalized observations and actions for it.
    """

    def __init__(self, network, normalize: bool = False, max_distance: float = 140.0, name=None):
        self._net = network
        self.normalize = normalize
        self.max_distance = max_distance
        self.name = name or "evolved"

    @classmethod
    def load(
        cls, path: str | Path, players: int = 11, normalize: bool = False, max_distance=140.0
    ) -> EvolvedTeam:
        """Loads a genome file (``champion.json``, a hall-of-fame entry). A damaged file or
        one of another shape is a ValueError naming the file."""
        network = _core.EvolvedNetwork.load(str(path), players)
        return cls(network, normalize, max_distance, name=f"evolved:{path}")

    @property
    def players(self) -> int:
        return self._net.players

    @property
    def hidden(self) -> int:
        return self._net.hidden

    def genome_json(self) -> str:
        return self._net.to_json()

    def reset(self, seed: int | None = None) -> None:
        self._net.reset()

    def act(self, observations: np.ndarray) -> np.ndarray:
        obs = np.ascontiguousarray(observations, dtype=np.float32)
        if self.normalize:
            obs = np.ascontiguousarray(
                soccer_spaces.denormalize_observation(obs, self.max_distance)
            )
        actions = self._net.act(obs)
        return soccer_spaces.normalize_action(actions) if self.normalize else actions

    def __repr__(self) -> str:
        return f"EvolvedTeam({self.name!r}, hidden={self.hidden}, players={self.players})"


def load_policy(
    spec: str, players: int = 11, normalize: bool = False, seed: int | None = None
) -> Policy:
    """A policy from a spec: a bot name (``still``, ``random``, ``chase``) or ``evolved:PATH``."""
    if spec.startswith("evolved:"):
        return EvolvedTeam.load(spec[len("evolved:") :], players=players, normalize=normalize)
    if spec in BOTS:
        return make_bot(spec, normalize=normalize, seed=seed)
    raise ValueError(f"unknown policy {spec!r}; expected one of {', '.join(BOTS)} or evolved:PATH")


def play_game(home: Policy, away: Policy, seed: int = 0, **options) -> dict:
    """Plays one game between two policies through the ParallelEnv; returns the final info
    (score, fitness, guidelines, cycles)."""
    from sos_soccer_env.parallel import parallel_env

    env = parallel_env(**options)
    n = env.players_per_team
    names = {"home": [f"home_{i}" for i in range(n)], "away": [f"away_{i}" for i in range(n)]}
    policies = {"home": home, "away": away}
    obs, _ = env.reset(seed=seed)
    for p in policies.values():
        p.reset(seed=seed)
    info = {}
    while env.agents:
        actions = {}
        for team, policy in policies.items():
            acts = policy.act(np.stack([obs[a] for a in names[team]]))
            actions.update(zip(names[team], acts))
        obs, _, _, _, info = env.step(actions)
    return info["home_0"]

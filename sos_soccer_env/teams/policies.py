"""Policies: one small protocol for evolved teams, built-in bots and learned models.

A policy controls one team::

    policy.reset(seed=None)            # before each game: clears recurrent state
    actions = policy.act(observations) # (players, 13) -> (players, 4), the env's units

``EvolvedTeam.load("champion.json")`` runs the genome's recurrent network in
Rust (one state per player, no Python loop over neurons) and plays exactly the
game ``sos-evolve play`` plays. ``PPOTeam.load("model.zip")`` is a
Stable-Baselines3 model trained by ``sos-baselines`` (needs the ``rl`` extra).
``load_policy("chase" | "still" | "random" | "evolved:PATH" | "ppo:PATH")``
builds any of them from a short spec.

Many games at once: ``PolicyBatch`` gives each of M matches its own policy
(a clone for stateful ones, a shared object for stateless ones) and computes
all their actions for an (M, players, 13) array, grouping the stateless ones
into one call (one network forward for a PPO model over every match).
"""

from __future__ import annotations

import inspect
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np

from sos_soccer_env import _core
from sos_soccer_env.teams.bots import BOTS, make_bot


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

    #: Per-player recurrent state: a batch of games needs one clone per game.
    stateless = False

    def __init__(self, network, normalize: bool = False, max_distance: float = 140.0, name=None):
        self._net = network
        self.normalize = normalize
        self.max_distance = max_distance
        self.name = name or "evolved"

    @classmethod
    def load(
        cls, path: str | Path, players: int = 11, normalize: bool = False, max_distance=140.0
    ) -> EvolvedTeam:
        """Loads a genome file (``champion.json``, a hall-of-fame entry). A missing file is
        a FileNotFoundError; a damaged one, one that is not a genome (a replay, a binary
        file) or one of another shape is a ValueError naming the file and what it is."""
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

    def rust_team(self):
        """The Rust network itself, when it plays in raw units (for ``play_game``)."""
        return None if self.normalize else self._net

    def clone(self) -> EvolvedTeam:
        """The same genome with its own, fresh recurrent state (one per game of a batch)."""
        network = _core.EvolvedNetwork.from_json(self._net.to_json(), self.players)
        return EvolvedTeam(network, self.normalize, self.max_distance, name=self.name)

    def reset(self, seed: int | None = None) -> None:
        self._net.reset()

    def act(self, observations: np.ndarray) -> np.ndarray:
        obs = np.ascontiguousarray(observations, dtype=np.float32)
        if self.normalize:
            obs = _core.denormalize_observation(obs, float(self.max_distance))
        actions = self._net.act(obs)
        return _core.normalize_action(actions) if self.normalize else actions

    def __repr__(self) -> str:
        return f"EvolvedTeam({self.name!r}, hidden={self.hidden}, players={self.players})"


class PPOTeam:
    """A Stable-Baselines3 model (``sos-baselines ppo``) as a team policy.

    The model shares its parameters over the players: it maps each player's 13
    normalized inputs to its 4 normalized outputs, so ``act`` takes any number
    of rows (players of one game, or of many games at once). ``normalize`` is the
    unit of the env it plays in: with ``normalize=False`` (raw units, the league's
    default) it converts observations and actions. Deterministic by default
    (the mean action), so a game is a function of the seed.
    """

    stateless = True

    def __init__(
        self,
        policy,
        normalize: bool = False,
        max_distance: float = 140.0,
        deterministic: bool = True,
        name: str | None = None,
    ):
        self.policy = policy
        self.normalize = normalize
        self.max_distance = max_distance
        self.deterministic = deterministic
        self.name = name or "ppo"

    @classmethod
    def load(
        cls,
        path: str | Path,
        normalize: bool = False,
        max_distance: float = 140.0,
        deterministic: bool = True,
        device: str = "cpu",
    ) -> PPOTeam:
        """Loads a model saved by ``sos-baselines`` (``model.zip``, a checkpoint, a pool
        snapshot). Needs the ``rl`` extra (stable-baselines3, torch)."""
        path = Path(path)
        if not path.is_file():
            raise ValueError(f"PPO model {str(path)!r} does not exist (expected a .zip file)")
        try:
            from stable_baselines3 import PPO
        except ImportError as err:
            raise ImportError(
                "loading a PPO model needs the 'rl' extra: "
                "pip install '.[rl]' in the sos-soccer checkout"
            ) from err
        try:
            model = PPO.load(str(path), device=device)
        except Exception as err:  # a damaged or foreign zip
            raise ValueError(f"{str(path)!r} is not a Stable-Baselines3 PPO model: {err}") from None
        shapes = (model.observation_space.shape, model.action_space.shape)
        if shapes != ((_core.OBS_SIZE,), (_core.ACTION_SIZE,)):
            raise ValueError(
                f"{str(path)!r} maps {shapes[0]} to {shapes[1]}; a team policy maps one "
                f"player's ({_core.OBS_SIZE},) inputs to ({_core.ACTION_SIZE},)"
            )
        model.policy.set_training_mode(False)
        return cls(model.policy, normalize, max_distance, deterministic, name=f"ppo:{path}")

    def reset(self, seed: int | None = None) -> None:
        pass

    def act(self, observations: np.ndarray) -> np.ndarray:
        obs = np.asarray(observations, dtype=np.float32)
        if not self.normalize:
            obs = _core.normalize_observation(obs, float(self.max_distance))
        actions, _ = self.policy.predict(obs, deterministic=self.deterministic)
        actions = np.clip(np.asarray(actions, dtype=np.float32), -1.0, 1.0)
        return actions if self.normalize else _core.denormalize_action(actions)

    def __repr__(self) -> str:
        return f"PPOTeam({self.name!r})"


def _torch():
    try:
        import torch
    except ImportError as err:
        raise ImportError(
            "a MAPPO model needs the 'rl' extra: "
            f"pip install '.[rl]' in the sos-soccer checkout ({err})"
        ) from None
    return torch


def mappo_actor_network(hidden: int, outputs: int = _core.ACTION_SIZE):
    """MAPPO's actor (``sos-baselines train --algo mappo``): each player's 13
    normalized inputs -> the Gaussian's mean of its 4 outputs (torch). Models
    made before 2026-12-17 (commit a14f8c9 and earlier) have ``outputs=8``: the
    4 means, then a raw scale per output; a team plays the means of either."""
    nn = _torch().nn
    return nn.Sequential(
        nn.Linear(_core.OBS_SIZE, hidden),
        nn.Tanh(),
        nn.Linear(hidden, hidden),
        nn.Tanh(),
        nn.Linear(hidden, outputs),
    )


class MAPPOTeam:
    """A MAPPO actor of ``sos-baselines`` as a team policy (parameters shared by the
    players, like ``PPOTeam``). It plays the mean action, the tanh of the Gaussian's
    mean, so a game is a function of its seed. ``normalize`` is the unit of the env it
    plays in (raw by default, like the league's). Files are torch state dicts, loaded
    with ``weights_only=True``: loading one runs no code."""

    stateless = True

    def __init__(self, actor, normalize: bool = False, max_distance: float = 140.0,
                 name: str = "mappo"):  # fmt: skip
        self.actor = actor
        self.normalize = normalize
        self.max_distance = max_distance
        self.name = name

    @classmethod
    def load(cls, path: str | Path, normalize: bool = False) -> MAPPOTeam:
        path = Path(path)
        if not path.is_file():
            raise ValueError(f"MAPPO model {str(path)!r} does not exist (expected a .pt file)")
        torch = _torch()
        try:
            saved = torch.load(path, map_location="cpu", weights_only=True)
            # The last layer's rows: 4 (the means) or, in older models, 8.
            outputs = int(saved["actor"]["4.weight"].shape[0])
            actor = mappo_actor_network(int(saved["hidden"]), outputs)
            actor.load_state_dict(saved["actor"])
        except Exception as err:  # a damaged or foreign file
            raise ValueError(
                f"{str(path)!r} is not a MAPPO model of sos-baselines: {err}"
            ) from None
        actor.eval()
        return cls(actor, normalize, name=f"mappo:{path}")

    def reset(self, seed: int | None = None) -> None:
        pass

    def act(self, observations: np.ndarray) -> np.ndarray:
        torch = _torch()
        obs = np.asarray(observations, dtype=np.float32)
        if not self.normalize:
            obs = _core.normalize_observation(obs, float(self.max_distance))
        with torch.no_grad():
            out = self.actor(torch.from_numpy(np.ascontiguousarray(obs)))
        actions = torch.tanh(out[..., : _core.ACTION_SIZE]).numpy().astype(np.float32)
        return actions if self.normalize else _core.denormalize_action(actions)

    def __repr__(self) -> str:
        return f"MAPPOTeam({self.name!r})"


def load_policy(
    spec: str, players: int = 11, normalize: bool = False, seed: int | None = None
) -> Policy:
    """A policy from a spec: a bot name (``still``, ``random``, ``chase``, ...),
    ``evolved:PATH`` (a genome file), ``ppo:PATH`` (an IPPO model zip of
    ``sos-baselines``) or ``mappo:PATH`` (a MAPPO ``.pt`` of ``sos-baselines``)."""
    if spec.startswith("evolved:"):
        return EvolvedTeam.load(spec[len("evolved:") :], players=players, normalize=normalize)
    if spec.startswith("ppo:"):
        return PPOTeam.load(spec[len("ppo:") :], normalize=normalize)
    if spec.startswith("mappo:"):
        return MAPPOTeam.load(spec[len("mappo:") :], normalize=normalize)
    if spec in BOTS:
        return make_bot(spec, normalize=normalize, seed=seed)
    raise ValueError(
        f"unknown policy {spec!r}; expected one of {', '.join(BOTS)}, evolved:PATH, ppo:PATH "
        "or mappo:PATH"
    )


def _reset(policy, seed: int | None) -> None:
    reset = getattr(policy, "reset", None)
    if reset is None:
        return
    if "seed" in inspect.signature(reset).parameters:
        reset(seed=seed)
    else:
        reset()


class PolicyBatch:
    """One policy per match of a batch of M matches, acting for one team in each.

    ``assign(i, policy, seed)`` gives match i its policy for the next game and resets
    it: a policy with ``stateless = True`` (still, chase, PPO) is shared by every match
    it plays and gets one call for all of them; any other policy with ``clone()``
    (evolved teams, the random bot) gets a fresh clone per match, so recurrent state
    and random streams are per game, the same as in ``envs.parallel.play_game``. A policy with
    neither is shared and called once per match (give a stateful policy ``clone()``).
    """

    def __init__(self, num_matches: int):
        self.num_matches = num_matches
        self.slots: list = [None] * num_matches

    def assign(self, index: int, policy, seed: int | None = None) -> None:
        if not _stateless(policy):
            policy = _clone(policy)
        _reset(policy, seed)
        self.slots[index] = policy

    def act(self, observations: np.ndarray) -> np.ndarray:
        """(M, players, 13) -> (M, players, 4) float32, in the policies' units."""
        m, p, _ = observations.shape
        if m != self.num_matches:
            raise ValueError(f"observations are for {m} matches, the batch has {self.num_matches}")
        out = np.empty((m, p, _core.ACTION_SIZE), dtype=np.float32)
        shared: dict[int, list[int]] = {}
        for i, policy in enumerate(self.slots):
            if policy is None:
                raise ValueError(f"match {i} has no policy: call assign({i}, policy) first")
            if _stateless(policy):
                shared.setdefault(id(policy), []).append(i)
            else:
                out[i] = _checked(policy, policy.act(observations[i]), (p, 4))
        for rows in shared.values():
            policy = self.slots[rows[0]]
            flat = observations[rows].reshape(len(rows) * p, -1)
            acts = _checked(policy, policy.act(flat), (len(rows) * p, 4))
            out[rows] = acts.reshape(len(rows), p, -1)
        return out


def _stateless(policy) -> bool:
    return bool(getattr(policy, "stateless", False))


def _clone(policy):
    clone = getattr(policy, "clone", None)
    return clone() if callable(clone) else policy


def _checked(policy, actions, shape) -> np.ndarray:
    a = np.asarray(actions, dtype=np.float32)
    if a.shape != shape:
        raise ValueError(f"policy {policy!r} returned actions of shape {a.shape}, expected {shape}")
    return a

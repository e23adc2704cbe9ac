"""MAPPO's critics (issue 37, item 6): the time of a critic's part of one update.

A rollout of the default command (128 matches x 32 cycles, 11 players): GAE's two
forwards (the rollout and its next states) and 2 epochs of 4 minibatch steps (1 024
match-cycles, 11 264 player-steps, each), on one thread, best of 3. Four critics:
the team's value (``--critic team``), one output a player from the state (``--critic
player``), and two designs not taken, each player's 13 inputs and one-hot index fed
beside the state, as one concatenated first layer and with that layer split (the
state's part once a match)::

    .venv/bin/python benchmarks/bench_critic.py

Needs the ``rl`` extra. The figures quoted in docs/rl-baselines.md come from it.
"""

from __future__ import annotations

import time

import torch
from torch import nn

from sos_soccer_env.rl.mappo import critic_module, critic_network

STATE, CLOCKLESS, OBS, PLAYERS, HIDDEN = 137, 136, 13, 11, 64


class InputsConcatenated(nn.Module):
    """A value from [state, the player's inputs, its one-hot index], once a player."""

    def __init__(self):
        super().__init__()
        self.net = critic_network(CLOCKLESS + OBS + PLAYERS, HIDDEN)
        self.register_buffer("ids", torch.eye(PLAYERS))

    def forward(self, state, obs):
        rows = obs.shape[:-1]
        shared = state[..., :CLOCKLESS].unsqueeze(-2).expand(*rows, CLOCKLESS)
        return self.net(torch.cat([shared, obs, self.ids.expand(*rows, PLAYERS)], -1))


class InputsSplit(nn.Module):
    """The same network, its first layer split: the state's part once a match."""

    def __init__(self):
        super().__init__()
        self.state = nn.Linear(CLOCKLESS, HIDDEN)
        self.inputs = nn.Linear(OBS, HIDDEN, bias=False)
        self.index = nn.Parameter(torch.zeros(PLAYERS, HIDDEN))
        self.rest = nn.Sequential(nn.Tanh(), nn.Linear(HIDDEN, HIDDEN), nn.Tanh(),
                                  nn.Linear(HIDDEN, 1))  # fmt: skip

    def forward(self, state, obs):
        shared = self.state(state[..., :CLOCKLESS]).unsqueeze(-2)
        return self.rest(shared + self.inputs(obs) + self.index)


def main() -> None:
    torch.set_num_threads(1)
    torch.manual_seed(0)
    state, obs = torch.rand(128, 32, STATE), torch.rand(128, 32, PLAYERS, OBS)
    flat_state, flat_obs = state.reshape(-1, STATE), obs.reshape(-1, PLAYERS, OBS)
    critics = {
        "team (--critic team)": critic_module("team", STATE, PLAYERS, HIDDEN, "termination"),
        "an output a player (--critic player)": critic_module("player", STATE, PLAYERS,
                                                              HIDDEN, "truncation"),
        "inputs and index, concatenated": InputsConcatenated(),
        "inputs and index, first layer split": InputsSplit(),
    }  # fmt: skip
    for name, critic in critics.items():
        best = []
        for _ in range(3):
            start = time.perf_counter()
            with torch.no_grad():
                for _ in range(2):
                    critic(state, obs)
            middle = time.perf_counter()
            for _ in range(2):
                for idx in torch.randperm(len(flat_state)).split(1024):
                    critic(flat_state[idx], flat_obs[idx]).square().mean().backward()
            best.append((middle - start, time.perf_counter() - middle))
        gae, update = min(best, key=sum)
        print(f"{name:38s} GAE {gae * 1e3:6.1f} ms, minibatches {update * 1e3:6.1f} ms, "
              f"in all {(gae + update) * 1e3:6.1f} ms an update")  # fmt: skip


if __name__ == "__main__":
    main()

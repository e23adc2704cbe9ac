"""Warm start by behaviour cloning: a learner that begins as a teacher team plays.

``sos-baselines train --warm-start chase`` first plays the teacher (any team
spec: a bot, ``evolved:PATH``, ``ppo:PATH``) as the learner's side of the
training env against the opponent pool of the arguments, records every
player's inputs, the teacher's actions and the rewards of the training preset,
then fits the learner to them before PPO starts: the actor's mean action to
the teacher's action (mean squared error, normalized units), and the critic to
the discounted returns the teacher earned (so the first PPO updates are made
with a critic that already knows what a state is worth, and do not undo the
clone). This is kickstarting in its simplest form (Schmitt et al. 2018; the
supervised start of AlphaStar, Vinyals et al. 2019): the RL that follows is
plain IPPO or MAPPO.

The demonstrations are whole games: every match of the env starts together and
a game is ``max_cycles`` cycles, so ``games`` games a match are
``games * max_cycles`` steps and every return is complete (no bootstrap).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np


@dataclass
class Demonstrations:
    """What the teacher saw, did and earned; one row per learner player-cycle
    (``observations``, ``actions``, ``returns``), and one per match-cycle for the
    centralized critic (``states``, ``team_returns``: the mean over the team)."""

    observations: np.ndarray  # (N, 13) normalized
    actions: np.ndarray  # (N, 4) normalized, clipped to [-1, 1]
    returns: np.ndarray  # (N,) discounted return of each player
    states: np.ndarray  # (N / players, state_size)
    team_returns: np.ndarray  # (N / players,)
    games: int
    seconds: float


def collect(env, teacher, games: int, gamma: float) -> Demonstrations:
    """Plays ``games`` whole games in every match of ``env`` (a fresh
    ``SharedTeamVecEnv``) with ``teacher`` (in normalized units) as the learner."""
    if games < 1:
        raise ValueError(f"warm-start games must be >= 1, got {games}")
    started = time.perf_counter()
    steps = games * env.config["max_cycles"]
    m, n = env.num_matches, env.players_per_team
    obs_rows, act_rows, rewards, dones, states = [], [], [], [], []
    obs = env.reset()
    games_before = env.games_played
    for _ in range(steps):
        states.append(env.states())
        actions = np.clip(np.asarray(teacher.act(obs), np.float32), -1.0, 1.0)
        obs_rows.append(obs)
        act_rows.append(actions)
        obs, r, d, _ = env.step(actions)
        rewards.append(r)
        dones.append(d)
    if env.games_played - games_before != games * m:
        raise RuntimeError(  # every game lasts max_cycles: a mismatch is a bug, not input
            f"warm start expected {games * m} whole games, played {env.games_played - games_before}"
        )
    returns = discounted_returns(np.asarray(rewards), np.asarray(dones), gamma)
    team = returns.reshape(steps, m, n).mean(axis=2)
    return Demonstrations(
        observations=np.concatenate(obs_rows),
        actions=np.concatenate(act_rows),
        returns=returns.reshape(-1).astype(np.float32),
        states=np.concatenate(states),
        team_returns=team.reshape(-1).astype(np.float32),
        games=games * m,
        seconds=time.perf_counter() - started,
    )


def discounted_returns(rewards: np.ndarray, dones: np.ndarray, gamma: float) -> np.ndarray:
    """``G_t = r_t + gamma * G_{t+1}``, restarted after each ``done``; ``rewards`` and
    ``dones`` are (steps, envs), and the last step must end every env's game."""
    returns = np.zeros(rewards.shape, np.float64)
    following = np.zeros(rewards.shape[1:])
    for t in range(len(rewards) - 1, -1, -1):
        following = rewards[t] + gamma * np.where(dones[t], 0.0, following)
        returns[t] = following
    return returns


def fit(parameters, loss_of_batch, rows: int, epochs: int, batch_size: int, seed: int,
        learning_rate: float = 1e-3) -> list[float]:  # fmt: skip
    """Adam over ``epochs`` shuffled passes of minibatches of ``rows`` row indices,
    the learning rate decayed linearly to a tenth; returns each epoch's mean loss."""
    import torch

    parameters = list(parameters)
    optimizer = torch.optim.Adam(parameters, learning_rate)
    total_steps = epochs * -(-rows // batch_size)
    schedule = torch.optim.lr_scheduler.LambdaLR(
        optimizer, lambda step: 1.0 - 0.9 * min(step / max(total_steps, 1), 1.0)
    )
    generator = torch.Generator().manual_seed(seed)
    history = []
    for _ in range(epochs):
        total = 0.0
        for idx in torch.randperm(rows, generator=generator).split(batch_size):
            loss = loss_of_batch(idx)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            schedule.step()
            total += float(loss.detach()) * len(idx)
        history.append(total / rows)
    return history


def saturating_error(mean, target):
    """``mean - target``, except that a target on a bound of [-1, 1] is met by any mean
    at or beyond it: the env clips actions, and the teacher's full dash (1) learned by
    plain squared error would come out a little short of it (0.97: slower players,
    which lose the race to the ball; measured, the clone then won 35% against chase
    instead of 57% with the teacher's dash and kick power)."""
    error = mean - target
    error = error.where(~(target >= 1.0) | (error < 0), error.new_zeros(()))
    return error.where(~(target <= -1.0) | (error > 0), error.new_zeros(()))


def clone_into_sb3(policy, demos: Demonstrations, epochs: int, seed: int) -> dict:
    """Fits an SB3 ``ActorCriticPolicy``: its mean action to the teacher's, its value
    to the teacher's returns. Returns the losses of the last epoch."""
    import torch

    started = time.perf_counter()
    obs = torch.from_numpy(demos.observations)
    returns = torch.from_numpy(demos.returns)

    def critic_loss(idx):
        _, latent_vf = policy.mlp_extractor(policy.extract_features(obs[idx]))
        return ((policy.value_net(latent_vf).squeeze(-1) - returns[idx]) ** 2).mean()

    critic_params = [*policy.mlp_extractor.value_net.parameters(), *policy.value_net.parameters()]
    a = fit(sb3_actor_parameters(policy), sb3_actor_loss(policy, demos), len(obs), epochs,
            4096, seed)  # fmt: skip
    c = fit(critic_params, critic_loss, len(obs), epochs, 4096, seed + 1)
    return {"actor_mse": round(a[-1], 6), "critic_mse": round(c[-1], 6),
            "fit_s": round(time.perf_counter() - started, 1)}  # fmt: skip


def clone_into_mappo(actor_net, critic, demos: Demonstrations, epochs: int,
                     seed: int) -> dict:  # fmt: skip
    """Fits the MAPPO actor (its tanh-squashed mean, the first 4 outputs of
    ``actor_net``) to the teacher's actions and the critic (``mappo.critic_module``:
    ``critic(states, observations)``, a value per player) to the returns: each
    player's (``PlayerValue``), or the team's mean (``TeamValue``, one value)."""
    import torch

    started = time.perf_counter()
    obs = demos.observations
    states = torch.from_numpy(demos.states)
    players = len(obs) // len(states)
    if not critic.per_player:
        team_returns = torch.from_numpy(demos.team_returns)

        def critic_loss(idx):
            return ((critic(states[idx], None)[:, 0, 0] - team_returns[idx]) ** 2).mean()
    else:
        # Rows of (match-cycle, player), in the order of the states.
        observations = torch.from_numpy(obs).reshape(len(states), players, -1)
        returns = torch.from_numpy(demos.returns).reshape(len(states), players)

        def critic_loss(idx):
            values = critic(states[idx], observations[idx]).squeeze(-1)
            return ((values - returns[idx]) ** 2).mean()

    a = fit(actor_net.parameters(), mappo_actor_loss(actor_net, demos), len(obs), epochs, 4096,
            seed)  # fmt: skip
    c = fit(critic.parameters(), critic_loss, len(states), epochs, max(1, 4096 // players),
            seed + 1)  # fmt: skip
    return {"actor_mse": round(a[-1], 6), "critic_mse": round(c[-1], 6),
            "fit_s": round(time.perf_counter() - started, 1)}  # fmt: skip


class Anchor:
    """Keeps the actor near the teacher early in RL: after each PPO update, a few
    minibatch steps of the warm start's actor loss, their number fading linearly from
    ``steps_per_update`` to none at ``until`` player-steps (``--warm-start-anchor``).
    Without it the first updates, made on noisy advantages, walked the clone away
    from the teacher (measured: from 50% against chase to 5-15% within 2 million
    player-steps) before RL had found anything better. The regularizer of
    kickstarting (Schmitt et al. 2018), as separate steps with their own optimizer."""

    def __init__(self, actor_loss_of, parameters, rows: int, until: int,
                 steps_per_update: int = 4, batch_size: int = 4096, seed: int = 0,
                 learning_rate: float = 1e-4):  # fmt: skip
        if steps_per_update < 1:
            raise ValueError(f"anchor steps per update must be >= 1, got {steps_per_update}")
        import torch

        self.rows = rows
        self.loss_of = actor_loss_of
        self.optimizer = torch.optim.Adam(list(parameters), learning_rate)
        self.until = until
        self.steps_per_update = steps_per_update
        self.batch_size = batch_size
        self.generator = torch.Generator().manual_seed(seed)
        self.steps_done = 0

    def after_update(self, timesteps: int) -> int:
        """The anchor's steps after an update at ``timesteps``; returns how many ran."""
        import torch

        if timesteps >= self.until:
            return 0
        count = int(np.ceil(self.steps_per_update * (1.0 - timesteps / self.until)))
        for _ in range(count):
            idx = torch.randint(self.rows, (self.batch_size,), generator=self.generator)
            loss = self.loss_of(idx)
            self.optimizer.zero_grad()
            loss.backward()
            self.optimizer.step()
        self.steps_done += count
        return count


def sb3_actor_loss(policy, demos: Demonstrations):
    """The warm start's actor loss of an SB3 policy, as a function of row indices."""
    import torch

    obs = torch.from_numpy(demos.observations)
    actions = torch.from_numpy(demos.actions)

    def loss(idx):
        latent_pi, _ = policy.mlp_extractor(policy.extract_features(obs[idx]))
        return (saturating_error(policy.action_net(latent_pi), actions[idx]) ** 2).mean()

    return loss


def sb3_actor_parameters(policy) -> list:
    params = [*policy.mlp_extractor.policy_net.parameters(), *policy.action_net.parameters()]
    if policy.share_features_extractor:
        params += list(policy.features_extractor.parameters())
    return params


def mappo_actor_loss(actor_net, demos: Demonstrations):
    """The warm start's actor loss of the MAPPO actor (its tanh-squashed mean)."""
    import torch

    obs = torch.from_numpy(demos.observations)
    # The actor's tanh never reaches a bound: aim a hair inside it.
    targets = torch.from_numpy(demos.actions).clamp(-0.999, 0.999)
    act = targets.shape[1]

    def loss(idx):
        return ((torch.tanh(actor_net(obs[idx])[:, :act]) - targets[idx]) ** 2).mean()

    return loss


# -- the warm start of sos-baselines ---------------------------------------------------


def demonstrations(args, options: dict, schedule):
    """The teacher's games (``--warm-start``) against the ladder's teams, one drawn per
    game, on seeds apart from training's (``--seed`` + 10^6)."""
    from sos_soccer_env.rl.sb3 import OpponentPool, SharedTeamVecEnv
    from sos_soccer_env.study.league import parse_participant
    from sos_soccer_env.teams.policies import load_policy

    _, spec = parse_participant(args.warm_start)
    teacher = load_policy(spec, normalize=True)
    opponents = [o.policy for o in schedule.ladder] or [teacher]
    env = SharedTeamVecEnv(
        args.num_matches, opponent=OpponentPool(opponents), learner_side=args.side,
        seed=args.seed + 1_000_000, **options,
    )  # fmt: skip
    return collect(env, teacher, args.warm_start_games, args.gamma)


def record(args, demos: Demonstrations) -> dict:
    """What run.json keeps of a warm start."""
    return {
        "teacher": args.warm_start,
        "games": demos.games,
        "player_steps": len(demos.observations),
        "epochs": args.warm_start_epochs,
        "collect_s": round(demos.seconds, 1),
    }

"""The learners' value targets (issue 37, item 6): the final whistle as a time limit,
bootstrapped from the whistle's own observation and state, and MAPPO's value per player.

The expectations are worked by hand: GAE over a short rollout with a whistle in it,
SB3's reward at the whistle plus the discounted value of the terminal observation, and
the best a single team value can do against returns that differ by player.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")


def need_torchrl():
    pytest.importorskip("torch")
    pytest.importorskip("torchrl")


# -- the env: the whistle's observation and state -------------------------------------------


def test_the_env_keeps_the_whistle_s_state_and_observations_through_the_autoreset():
    from sos_soccer_env.rl.sb3 import SharedTeamVecEnv

    def env(max_cycles, whistle="termination"):
        e = SharedTeamVecEnv(2, opponent="chase", learner_side="both", seed=4,
                             max_cycles=max_cycles, whistle=whistle, noise=True,
                             start_jitter=1.0)  # fmt: skip
        e.reset()
        return e

    short, longer = env(5, "truncation"), env(6)
    rng = np.random.default_rng(1)
    for t in range(5):
        actions = rng.uniform(-1, 1, (22, 4)).astype(np.float32)
        _, _, dones, infos = short.step(actions)
        obs_longer = longer.step(actions)[0]
        if t < 4:  # no whistle yet: the step's end is the current state
            assert not dones.any()
            assert np.array_equal(short.final_states(), short.states())
            assert np.array_equal(short.final_observations(), obs_longer)
    assert dones.all()
    assert all(i["TimeLimit.truncated"] is True for i in infos)
    # The game of 6 cycles is, after 5, where the game of 5 stood at its whistle (the clock
    # apart): the whistle's state, not the kick-off of the next game.
    final = short.final_states()
    assert np.array_equal(final[:, :-1], longer.states()[:, :-1])
    assert np.allclose(final[:, -1], 1.0) and np.allclose(short.states()[:, -1], 0.0)
    assert not np.array_equal(short.states()[:, :-1], final[:, :-1])
    terminal = np.stack([i["terminal_observation"] for i in infos])
    assert np.array_equal(short.final_observations(), terminal)
    assert np.array_equal(terminal, obs_longer)
    # The game's own semantics (SPEC 4) stay the default: a termination.
    plain = env(2)
    plain.step(np.zeros((22, 4), np.float32))
    infos = plain.step(np.zeros((22, 4), np.float32))[3]
    assert all(i["TimeLimit.truncated"] is False for i in infos)
    with pytest.raises(ValueError, match="whistle must be one of"):
        SharedTeamVecEnv(1, whistle="end")


# -- IPPO: SB3 bootstraps the terminal observation --------------------------------------


def test_ippo_adds_the_discounted_value_of_the_whistle_s_observation_to_its_last_reward():
    """SB3's PPO, at a truncation: r_T + gamma * V(terminal observation); at a
    termination the reward alone. The same seed gives both runs the same actions and
    rewards, so the two buffers differ at the whistle by exactly that value."""
    import torch
    from stable_baselines3 import PPO

    from sos_soccer_env.rl.sb3 import SharedTeamVecEnv, SharedTeamVecMonitor

    def rollout(whistle):
        env = SharedTeamVecEnv(1, opponent="chase", seed=3, max_cycles=4, whistle=whistle)
        model = PPO("MlpPolicy", SharedTeamVecMonitor(env), n_steps=4, batch_size=44,
                    gamma=0.9, seed=0, device="cpu")  # fmt: skip
        _, callback = model._setup_learn(44, callback=None)
        callback.on_training_start(locals(), globals())
        model.collect_rollouts(model.env, callback, model.rollout_buffer, n_rollout_steps=4)
        with torch.no_grad():
            obs = torch.as_tensor(env.final_observations())
            values = model.policy.predict_values(obs).numpy()[:, 0]
        return model.rollout_buffer.rewards.copy(), values

    ended, _ = rollout("termination")
    truncated, values = rollout("truncation")
    assert ended.shape == (4, 11)
    assert np.array_equal(truncated[:3], ended[:3])
    assert np.allclose(truncated[3], ended[3] + 0.9 * values, atol=1e-6)
    assert np.abs(values).max() > 1e-4  # a real correction, not a zero value


# -- MAPPO: GAE with a truncation, by hand ---------------------------------------------------


class ValueInState:
    """A stand-in critic: V = the state's first entry, for every player."""

    @staticmethod
    def module(players: int):
        import torch

        class Value(torch.nn.Module):
            def forward(self, state, observation):
                return state[..., :1].unsqueeze(-2).expand(*state.shape[:-1], players, 1)

        return Value()


def hand_rollout(whistle: str):
    """One match, one player, 4 steps with a reward of 1 each; the state's first entry is
    the critic's value: 1, 2, 3 in the first game, whose whistle (after step 3) leaves a
    state worth 4; then the next game's kick-off, worth 5, whose step leads to 6."""
    import torch

    from sos_soccer_env.rl.mappo import transition

    values = [1.0, 2.0, 3.0, 5.0]
    ends = [2.0, 3.0, 4.0, 6.0]  # the value at each step's end (the whistle's state: 4)
    frames = []
    for t in range(4):
        from tensordict import TensorDict

        td = TensorDict({"players": {"observation": torch.zeros(1, 1, 13),
                                     "action": torch.zeros(1, 1, 4),
                                     "action_log_prob": torch.zeros(1, 1)},
                         "state": torch.tensor([[values[t]]])}, batch_size=[1])  # fmt: skip
        td["next"] = transition(
            np.zeros((1, 1, 13), np.float32), np.ones((1, 1), np.float32),
            np.array([[t == 2]]), np.array([[ends[t]]], np.float32), whistle,
        )  # fmt: skip
        frames.append(td)
    return torch.stack(frames, dim=1)


@pytest.mark.parametrize(
    "whistle, advantages",
    [
        # gamma 0.9, lambda 0.8: delta_t = r + gamma * V(end_t) - V(s_t), A_t = delta_t +
        # gamma * lambda * A_{t+1} within a game. Truncation: deltas 1.8, 1.7, 1.6 (the
        # whistle's state bootstrapped: 1 + 0.9 * 4 - 3), then 1.4 (1 + 0.9 * 6 - 5);
        # A_1 = 1.7 + 0.72 * 1.6 = 2.852, A_0 = 1.8 + 0.72 * 2.852 = 3.85344.
        ("truncation", [3.85344, 2.852, 1.6, 1.4]),
        # Termination: nothing after the whistle, delta_2 = 1 - 3 = -2;
        # A_1 = 1.7 - 1.44 = 0.26, A_0 = 1.8 + 0.72 * 0.26 = 1.9872.
        ("termination", [1.9872, 0.26, -2.0, 1.4]),
    ],
)
def test_mappo_gae_bootstraps_the_whistle_only_when_it_is_a_truncation(whistle, advantages):
    need_torchrl()
    from sos_soccer_env.rl.mappo import action_scale, make_loss, sampling_policy
    from sos_soccer_env.rl.mappo import advantages as compute
    from sos_soccer_env.teams.policies import mappo_actor_network

    policy = sampling_policy(mappo_actor_network(8), action_scale(-1.0))
    loss = make_loss(policy, ValueInState.module(1), 0.0, gamma=0.9, lmbda=0.8)
    data = hand_rollout(whistle)
    compute(loss, data)
    got = data["players", "advantage"].reshape(-1).double().numpy()
    assert got == pytest.approx(advantages, abs=1e-5)
    targets = data["players", "value_target"].reshape(-1).double().numpy()
    assert targets == pytest.approx(np.add(advantages, [1, 2, 3, 5]), abs=1e-5)


def test_a_value_per_player_fits_returns_that_differ_by_player_and_a_team_value_cannot():
    """In one state player j's return is j / 10. A value per player (from the state, an
    output for each player) fits each; one team value's best is their mean, 0.5, with an RMS
    error of sqrt(mean((j - 5)^2)) / 10 = sqrt(10) / 10 = 0.316."""
    need_torchrl()
    import torch

    from sos_soccer_env.rl.mappo import PlayerValue, TeamValue, critic_module

    torch.manual_seed(0)
    state = torch.rand(1, 137) * 2 - 1  # the env's states and inputs lie in about [-1, 1]
    obs = torch.rand(1, 11, 13) * 2 - 1
    target = torch.arange(11.0).reshape(1, 11, 1) / 10

    def fit(critic):
        opt = torch.optim.Adam(critic.parameters(), 3e-3)
        for _ in range(400):
            loss = ((critic(state, obs) - target) ** 2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
        with torch.no_grad():
            return critic(state, obs), float(((critic(state, obs) - target) ** 2).mean().sqrt())

    player = critic_module("player", 137, 11, 16, "truncation")
    team = critic_module("team", 137, 11, 16, "termination")
    assert isinstance(player, PlayerValue) and isinstance(team, TeamValue)
    # With the whistle a truncation the critic does not read the clock (the last entry).
    assert player.inputs == 136 and team.inputs == 137
    # Player j's value is the network's output j; the state is all it reads.
    values = player(state, obs)
    assert values.shape == (1, 11, 1)
    assert torch.equal(values[0, :, 0], player.net(state[:, :136])[0])
    assert torch.equal(player(state, torch.zeros_like(obs)), values)
    _, player_rms = fit(player)
    team_values, team_rms = fit(team)
    assert player_rms < 0.02
    assert team_rms == pytest.approx(np.sqrt(10) / 10, abs=0.005)
    assert torch.allclose(team_values, torch.full_like(team_values, 0.5), atol=0.01)
    late = state.clone()
    late[0, -1] += 0.9  # the clock moves: a clock-blind critic's values stay
    assert torch.equal(player(late, obs), player(state, obs))
    with pytest.raises(ValueError, match="critic must be one of"):
        critic_module("joint", 137, 11, 16, "truncation")


# -- the train command --------------------------------------------------------------------


@pytest.mark.parametrize(
    "extra, critic, whistle, inputs",
    # The defaults are the documented runs' targets; the corrected ones are options.
    [([], "team", "termination", 137),
     (["--critic", "player", "--whistle", "truncation"], "player", "truncation", 136)],
)  # fmt: skip
def test_mappo_trains_with_each_critic_and_whistle(tmp_path, extra, critic, whistle, inputs):
    need_torchrl()
    from sos_soccer_env.rl import baselines

    code = baselines.main(
        ["train", "--algo", "mappo", "--opponent", "chase", "--timesteps", "880",
         "--seed", "1", "--out", str(tmp_path), "--num-matches", "2", "--n-steps", "20",
         "--batch-size", "110", "--n-epochs", "1", "--max-cycles", "15",
         "--eval-every", "100000", "--eval-seeds", "1", "--eval-opponents", "still",
         "--no-progress", *extra]
    )  # fmt: skip
    assert code == 0
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["mappo"]["critic"] == critic and run["mappo"]["whistle"] == whistle
    assert run["mappo"]["critic_inputs"] == inputs
    assert run["mappo"]["critic_outputs"] == (11 if critic == "player" else 1)
    assert run["games"] >= 4  # 2 matches x 40 cycles: whistles inside the rollouts


def test_ippo_refuses_a_team_critic(capsys):
    from sos_soccer_env.rl import baselines

    assert baselines.main(["train", "--algo", "ippo", "--critic", "team"]) == 2
    assert "--critic team is MAPPO's" in capsys.readouterr().err


def test_a_run_stored_before_the_options_resumes_with_its_old_targets(tmp_path):
    import argparse

    from sos_soccer_env.rl import resume
    from sos_soccer_env.rl.baselines import build_parser

    stored = vars(build_parser().parse_args(["train", "--algo", "mappo"]))
    for key in ("whistle", "critic"):
        stored.pop(key)
    (tmp_path / resume.ARGS_FILE).write_text(json.dumps(stored))
    (tmp_path / resume.STATE_FILE).write_text("{}")
    given = build_parser().parse_args(["train", "--resume", str(tmp_path)])
    defaults = vars(build_parser().parse_args(["train"]))
    merged = resume.resumed_args(argparse.Namespace(**vars(given)), defaults)
    assert merged.whistle == "termination" and merged.critic == "team"
    # Asking an old run for its own old targets is no change.
    given = build_parser().parse_args(["train", "--resume", str(tmp_path), "--critic", "team"])
    assert resume.resumed_args(given, defaults).critic == "team"


def test_the_warm_start_fits_each_critic_to_its_returns():
    """Demonstrations where player j always earned j / 10: the per-player critic learns
    each player's return, the team's critic their mean 0.5 (its target, the team return)."""
    need_torchrl()
    import torch

    from sos_soccer_env.rl.imitation import Demonstrations, clone_into_mappo
    from sos_soccer_env.rl.mappo import critic_module
    from sos_soccer_env.teams.policies import mappo_actor_network

    rng = np.random.default_rng(0)
    rows, n = 32, 11  # match-cycles
    returns = np.tile(np.arange(n) / 10, rows).astype(np.float32)
    demos = Demonstrations(
        observations=rng.uniform(-1, 1, (rows * n, 13)).astype(np.float32),
        actions=np.zeros((rows * n, 4), np.float32), returns=returns,
        states=rng.uniform(-1, 1, (rows, 137)).astype(np.float32),
        team_returns=np.full(rows, 0.5, np.float32), games=1, seconds=0.0,
    )  # fmt: skip
    torch.manual_seed(0)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # small networks: one thread is the fastest on shared cores
    try:
        for kind, whistle in (("player", "truncation"), ("team", "termination")):
            critic = critic_module(kind, 137, n, 32, whistle)
            fitted = clone_into_mappo(mappo_actor_network(8), critic, demos, 400, seed=1)
            assert fitted["critic_mse"] < 1e-3  # one value for all players: 0.1 per player
            with torch.no_grad():
                values = critic(torch.from_numpy(demos.states),
                                torch.from_numpy(demos.observations).reshape(rows, n, 13))
            want = np.arange(n) / 10 if kind == "player" else np.full(n, 0.5)
            assert np.abs(values[..., 0].numpy() - want).max() < 0.05, kind
    finally:
        torch.set_num_threads(threads)


def test_restarts_stored_before_the_options_name_the_old_targets_to_go_on_with():
    from sos_soccer_env.rl.restarts import _differences

    old = {"seed": 0, "train": {"algo": "mappo", "gamma": 0.99}}
    new = {"seed": 0, "train": {"algo": "mappo", "gamma": 0.99, "whistle": "truncation",
                                "critic": "player"}}  # fmt: skip
    assert _differences(old, new) == ["--critic: stored 'team', given 'player'",
                                      "--whistle: stored 'termination', given 'truncation'"]
    same = {"seed": 0, "train": {"algo": "mappo", "gamma": 0.99, "whistle": "termination",
                                 "critic": "team"}}  # fmt: skip
    assert _differences(old, same) == []

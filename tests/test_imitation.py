"""The warm start (``sos-baselines train --warm-start``, ``rl/imitation.py``): returns by
hand, a clone that plays like its teacher, and both algorithms' warm-started runs."""

import json

import numpy as np
import pytest

from sos_soccer_env.rl.imitation import discounted_returns
from tests.test_baselines import need


def test_discounted_returns_restart_after_each_game():
    rewards = np.array([[1.0, 0.0], [0.0, 2.0], [3.0, 0.0], [1.0, 4.0]])
    dones = np.array([[False, False], [True, False], [False, True], [True, True]])
    returns = discounted_returns(rewards, dones, 0.5)
    # env 0: games [1, 0] and [3, 1]; env 1: games [0, 2, 0] and [4].
    expected = np.array([[1.0, 0.0 + 0.5 * 2.0], [0.0, 2.0], [3.5, 0.0], [1.0, 4.0]])
    np.testing.assert_allclose(returns, expected)


def test_a_target_on_a_bound_is_met_by_any_mean_beyond_it():
    torch = need("torch")
    from sos_soccer_env.rl.imitation import saturating_error

    target = torch.tensor([1.0, 1.0, -1.0, -1.0, 0.5, 0.5])
    mean = torch.tensor([1.3, 0.9, -1.2, -0.7, 0.7, 0.2])
    expected = [0.0, -0.1, 0.0, 0.3, 0.2, -0.3]
    np.testing.assert_allclose(saturating_error(mean, target).numpy(), expected, atol=1e-6)


def test_a_clone_of_chase_acts_like_chase_on_games_it_was_not_fitted_on():
    need("stable_baselines3")
    torch = need("torch")
    from stable_baselines3 import PPO

    from sos_soccer_env.rl import imitation
    from sos_soccer_env.rl.sb3 import SharedTeamVecEnv
    from sos_soccer_env.teams.policies import load_policy

    torch.manual_seed(0)
    options = {"noise": True, "start_jitter": 1.0, "max_cycles": 100}
    chase = load_policy("chase", normalize=True)
    train_env = SharedTeamVecEnv(4, opponent="random", learner_side="both", seed=1, **options)
    demos = imitation.collect(train_env, chase, games=2, gamma=0.99)
    assert demos.observations.shape == (2 * 4 * 100 * 11, 13) and demos.games == 8
    assert demos.states.shape == (2 * 4 * 100, train_env.state_size)
    model = PPO("MlpPolicy", train_env, policy_kwargs={"net_arch": [64, 64]}, device="cpu")
    # The warm start's actor fit alone (clone_into_sb3 also fits the critic).
    torch.set_num_threads(1)  # a worker of its own per test file (pytest-xdist)
    losses = imitation.fit(imitation.sb3_actor_parameters(model.policy),
                           imitation.sb3_actor_loss(model.policy, demos),
                           len(demos.observations), 150, 4096, seed=0)  # fmt: skip
    assert losses[-1] < 0.05 and losses[-1] < 0.2 * losses[0]
    # Fresh games (other seeds, another opponent): the clone's mean action against
    # the Rust chase bot's on every player-cycle.
    test_env = SharedTeamVecEnv(2, opponent="still", learner_side="both", seed=77, **options)
    fresh = imitation.collect(test_env, chase, games=1, gamma=0.99)
    with torch.no_grad():
        obs = torch.from_numpy(fresh.observations)
        latent, _ = model.policy.mlp_extractor(model.policy.extract_features(obs))
        mean = model.policy.action_net(latent).clamp(-1, 1).numpy()
    error = np.abs(mean - fresh.actions).mean(axis=0)
    # dash, turn (the ball's direction) and kick power within a few percent of the range
    assert error[0] < 0.1 and error[1] < 0.05 and error[2] < 0.05, error


@pytest.mark.parametrize("algo", ["ippo", "mappo"])
def test_a_warm_started_run_records_its_teacher(tmp_path, algo):
    need("torch")
    need("stable_baselines3" if algo == "ippo" else "torchrl")
    from sos_soccer_env.rl import baselines

    code = baselines.main(
        ["train", "--algo", algo, "--warm-start", "chase", "--warm-start-games", "2",
         "--warm-start-epochs", "2", "--opponents", "still", "--no-self-play",
         "--target-kl", "0.01", "--warm-start-anchor-steps", "2",
         "--timesteps", "500", "--seed", "2", "--out", str(tmp_path), "--num-matches", "2",
         "--n-steps", "16", "--batch-size", "88", "--n-epochs", "1", "--max-cycles", "20",
         "--eval-seeds", "1", "--eval-opponents", "chase", "--no-progress"]
    )  # fmt: skip
    assert code == 0
    run = json.loads((tmp_path / "run.json").read_text())
    ws = run["warm_start"]
    assert ws["teacher"] == "chase" and ws["games"] == 2 * 2
    assert ws["player_steps"] == 2 * 2 * 20 * 11 and ws["epochs"] == 2
    assert ws["actor_mse"] >= 0 and ws["critic_mse"] >= 0
    # The anchor (default: fading out at 20 million player-steps) ran after every update.
    assert ws["anchor_until"] == 20_000_000 and ws["anchor_steps"] >= 2
    settings = run["ppo"] if algo == "ippo" else run["mappo"]
    assert settings["target_kl"] == 0.01
    # The clone RL started from is kept, and plays as a team.
    from sos_soccer_env.teams.policies import load_policy

    clone = load_policy(("ppo:" if algo == "ippo" else "mappo:")
                        + str(tmp_path / ("warm_start.zip" if algo == "ippo" else "warm_start.pt")))
    assert clone.act(np.zeros((11, 13), np.float32)).shape == (11, 4)


def test_the_anchor_fades_out_and_pulls_a_drifted_actor_back():
    torch = need("torch")
    from sos_soccer_env.rl.imitation import Anchor

    torch.manual_seed(0)
    net = torch.nn.Linear(3, 2)
    x = torch.randn(256, 3)
    target = x[:, :2] * 0.5

    def loss(idx):
        return ((net(x[idx]) - target[idx]) ** 2).mean()

    anchor = Anchor(loss, net.parameters(), rows=256, until=100, steps_per_update=4,
                    batch_size=64, learning_rate=0.05)  # fmt: skip
    before = float(loss(torch.arange(256)))
    # ceil(4 * (1 - t / 100)) steps: 4 at the start, 2 half way, 1 just before the end.
    assert [anchor.after_update(t) for t in (0, 50, 99, 100, 150)] == [4, 2, 1, 0, 0]
    for _ in range(20):
        anchor.after_update(0)
    assert float(loss(torch.arange(256))) < 0.5 * before


def test_warm_start_rejects_bad_arguments(capsys):
    from sos_soccer_env.rl import baselines

    assert baselines.main(["train", "--warm-start-games", "0"]) == 2
    assert "--warm-start-games must be >= 1" in capsys.readouterr().err
    assert baselines.main(["train", "--warm-start-anchor", "-1"]) == 2
    assert "--warm-start-anchor must be >= 0" in capsys.readouterr().err

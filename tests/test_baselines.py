"""RL baselines: policies (bots, evolved, PPO), SharedTeamVecEnv, the SuperSuit route, PPO.

Tests that need the ``rl`` extra (stable-baselines3, torch, supersuit) skip when it is
not installed, except in CI (env CI set), where the extra is part of the test install
and a missing package is a failure.
"""

import importlib
import json
import os
import time
from pathlib import Path

import numpy as np
import pytest

import sos_soccer_env
from sos_soccer_env import cli
from sos_soccer_env.envs.parallel import play_game
from sos_soccer_env.envs.spaces import (
    denormalize_action,
    denormalize_observation,
    normalize_action,
    normalize_observation,
)
from sos_soccer_env.teams.policies import EvolvedTeam, Policy, PolicyBatch, load_policy


def need(module: str):
    """Imports an ``rl``-extra module, or skips (never in CI)."""
    if os.environ.get("CI"):
        return importlib.import_module(module)  # CI installs the extra: fail, never skip
    try:
        return importlib.import_module(module)
    except ImportError as err:
        pytest.skip(f"{module} is not installed (the 'rl' extra: pip install -e '.[rl]'): {err}")


@pytest.fixture(scope="module")
def genome(tmp_path_factory):
    out = tmp_path_factory.mktemp("evo")
    args = ["train", "--population", "6", "--generations", "3", "--seed", "5"]
    assert cli.main(args + ["--out", str(out), "-q", "--force"]) == 0
    return out / "champion.json"


@pytest.fixture(scope="module")
def ppo_model(tmp_path_factory):
    """A tiny PPO run through the CLI (a few hundred timesteps)."""
    need("stable_baselines3")
    need("torch")
    from sos_soccer_env.rl import baselines

    out = tmp_path_factory.mktemp("ppo")
    start = time.perf_counter()
    code = baselines.main(
        ["ppo", "--opponent", "chase", "--timesteps", "600", "--seed", "0", "--out", str(out),
         "--num-matches", "2", "--n-steps", "16", "--batch-size", "88", "--n-epochs", "1",
         "--checkpoint-every", "300", "--max-cycles", "20", "--no-progress"]
    )  # fmt: skip
    assert code == 0
    assert time.perf_counter() - start < 60
    return out


# -- policies --------------------------------------------------------------------------


@pytest.mark.parametrize("spec", ["still", "random", "chase", "evolved"])
@pytest.mark.parametrize("normalize", [False, True])
def test_policy_shapes_and_units(spec, normalize, genome):
    policy = load_policy(f"evolved:{genome}" if spec == "evolved" else spec, normalize=normalize)
    assert isinstance(policy, Policy)
    env = sos_soccer_env.parallel_env(normalize=normalize)
    obs, _ = env.reset(seed=1)
    home = np.stack([obs[f"home_{i}"] for i in range(11)])
    policy.reset(seed=1)
    acts = policy.act(home)
    assert acts.shape == (11, 4) and acts.dtype == np.float32
    assert np.all(np.isfinite(acts))
    space = env.action_space("home_0")
    assert all(space.contains(a) for a in np.clip(acts, space.low, space.high))
    if normalize:
        assert np.all(np.abs(acts) <= 1.0)


def test_reset_replays_the_same_actions(genome):
    env = sos_soccer_env.parallel_env()
    obs, _ = env.reset(seed=2)
    home = np.stack([obs[f"home_{i}"] for i in range(11)])
    for policy in (EvolvedTeam.load(genome), load_policy("random", seed=4)):
        policy.reset(seed=7)
        first = [policy.act(home) for _ in range(3)]
        policy.reset(seed=7)
        again = [policy.act(home) for _ in range(3)]
        assert all(np.array_equal(a, b) for a, b in zip(first, again))


def test_unit_conversions_round_trip():
    rng = np.random.default_rng(0)
    raw_obs = rng.uniform(0, 140, (5, 13)).astype(np.float32)
    raw_obs[:, [1, 12]] = rng.uniform(-180, 180, (5, 2))
    raw_obs[:, 8] = rng.integers(0, 3, 5)
    back = denormalize_observation(normalize_observation(raw_obs), 140.0)
    np.testing.assert_allclose(back, raw_obs, rtol=1e-5, atol=1e-4)
    raw_act = rng.uniform([-100, -180, 0, -180], [100, 180, 100, 180], (5, 4)).astype(np.float32)
    np.testing.assert_allclose(denormalize_action(normalize_action(raw_act)), raw_act, atol=1e-3)


def test_clone_has_its_own_recurrent_state(genome):
    team = EvolvedTeam.load(genome)
    env = sos_soccer_env.parallel_env()
    obs, _ = env.reset(seed=3)
    home = np.stack([obs[f"home_{i}"] for i in range(11)])
    twin = team.clone()
    team.reset()
    twin.reset()
    team.act(home)
    team.act(home)  # advances team's state only
    fresh = EvolvedTeam.load(genome)
    fresh.reset()
    assert np.array_equal(twin.act(home), fresh.act(home))


def test_policy_batch_matches_one_policy_per_game(genome):
    batch = PolicyBatch(3)
    evolved = EvolvedTeam.load(genome)
    chase = load_policy("chase")
    for i, policy in enumerate([evolved, chase, evolved]):
        batch.assign(i, policy, seed=i)
    obs = np.random.default_rng(0).uniform(0, 50, (3, 11, 13)).astype(np.float32)
    obs[2] = obs[0]
    acts = batch.act(obs)
    assert acts.shape == (3, 11, 4)
    single = EvolvedTeam.load(genome)
    single.reset()
    np.testing.assert_array_equal(acts[0], single.act(obs[0]))
    np.testing.assert_array_equal(acts[1], chase.act(obs[1]))
    np.testing.assert_array_equal(acts[2], acts[0])  # a clone per game: its own fresh state
    with pytest.raises(ValueError, match="no policy"):
        PolicyBatch(2).act(obs[:2])


def test_load_policy_errors_name_the_spec(tmp_path):
    with pytest.raises(ValueError, match="ppo:PATH"):
        load_policy("dribble")
    with pytest.raises(ValueError, match="does not exist"):
        load_policy(f"ppo:{tmp_path / 'missing.zip'}")


# -- SharedTeamVecEnv ------------------------------------------------------------------


def test_shared_team_vec_env_shapes_dones_and_terminal_observation(genome):
    need("stable_baselines3")
    from sos_soccer_env.rl.sb3 import SharedTeamVecEnv

    env = SharedTeamVecEnv(
        3, opponent=f"evolved:{genome}", learner_side="both", seed=11, max_cycles=5
    )
    assert env.num_envs == 33
    assert env.observation_space.shape == (13,) and env.action_space.shape == (4,)
    obs = env.reset()
    assert obs.shape == (33, 13) and obs.dtype == np.float32
    assert np.all(np.abs(obs) <= 1.0)  # normalized by default
    zero = np.zeros((33, 4), np.float32)
    for t in range(5):
        obs, rewards, dones, infos = env.step(zero)
        assert obs.shape == (33, 13) and rewards.shape == (33,) and dones.shape == (33,)
        assert dones.all() == (t == 4)
    assert all(info["terminal_observation"].shape == (13,) for info in infos)
    assert all(info["TimeLimit.truncated"] is False for info in infos)
    games = [info["game"] for info in infos if "game" in info]
    assert len(games) == 3 and all(g["cycles"] == 5 for g in games)
    assert env.games_played == 3
    # After the whistle the match is reset at once: the new observation is a kick-off.
    assert not np.array_equal(obs, np.stack([i["terminal_observation"] for i in infos]))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros((3, 4), np.float32))


def test_shared_team_vec_env_is_seeded_and_matches_the_team_env():
    need("stable_baselines3")
    from sos_soccer_env.rl.sb3 import SharedTeamVecEnv

    def rollout(seed):
        env = SharedTeamVecEnv(2, opponent="chase", max_cycles=30, noise=True, start_jitter=1.0)
        env.seed(seed)
        out = [env.reset()]
        rng = np.random.default_rng(0)
        for _ in range(40):  # past a game's end: autoreset
            out.append(env.step(rng.uniform(-1, 1, (22, 4)).astype(np.float32))[0])
        return np.stack(out)

    assert np.array_equal(rollout(5), rollout(5))
    assert not np.array_equal(rollout(5), rollout(6))
    # The learner's rows are the home team's observations of a seeded match.
    env = SharedTeamVecEnv(1, opponent="chase", seed=9, start_jitter=1.0)
    par = sos_soccer_env.parallel_env(normalize=True, start_jitter=1.0)
    obs, _ = par.reset(seed=9)
    np.testing.assert_array_equal(env.reset(), np.stack([obs[f"home_{i}"] for i in range(11)]))

def test_shared_team_vec_monitor_gives_the_infos_of_sb3s_vec_monitor():
    need("stable_baselines3")
    from stable_baselines3.common.vec_env import VecMonitor

    from sos_soccer_env.rl.sb3 import SharedTeamVecEnv, SharedTeamVecMonitor

    def rollout(wrapper):
        env = wrapper(SharedTeamVecEnv(3, opponent="chase", seed=4, max_cycles=7))
        env.reset()
        rng = np.random.default_rng(1)
        steps = []
        for _ in range(16):  # two whole games and a part
            steps.append(env.step(rng.uniform(-1, 1, (33, 4)).astype(np.float32)))
        return env, steps

    ours, theirs = rollout(SharedTeamVecMonitor), rollout(VecMonitor)
    assert ours[0].episode_count == theirs[0].episode_count == 66
    episodes = 0
    for (o_obs, o_rew, o_done, o_infos), (t_obs, t_rew, t_done, t_infos) in zip(ours[1], theirs[1]):
        np.testing.assert_array_equal(o_obs, t_obs)
        np.testing.assert_array_equal(o_rew, t_rew)
        np.testing.assert_array_equal(o_done, t_done)
        for o, t in zip(o_infos, t_infos):
            assert o.keys() == t.keys()
            if "episode" in t:
                episodes += 1
                assert o["episode"]["r"] == t["episode"]["r"]
                assert o["episode"]["l"] == t["episode"]["l"] == 7
    assert episodes == 66
    np.testing.assert_array_equal(ours[0].episode_returns, theirs[0].episode_returns)



def test_shared_team_rewards_use_the_given_fitness_weights():
    need("stable_baselines3")
    from sos_soccer_env.rl.sb3 import SharedTeamVecEnv

    weights = {"coverage_weight": 0.001, "near_ball_weight": 0.01, "kick_weight": 0.05,
               "ball_towards_goal_weight": 0.02, "goal_weight": 1.0}  # fmt: skip
    env = SharedTeamVecEnv(2, opponent="still", seed=0, max_cycles=60, fitness=weights)
    chase = load_policy("chase", normalize=True)
    obs = env.reset()
    total = np.zeros(22)
    for _ in range(60):
        obs, rewards, dones, infos = env.step(chase.act(obs))
        total += rewards
    games = [info["game"] for info in infos if "game" in info]
    # Every player of a match gets the team's reward; a game's rewards add up to its fitness.
    assert np.allclose(total[:11], total[0]) and total[0] > 0
    assert total[0] == pytest.approx(games[0]["fitness_for"], rel=1e-4)


def test_opponent_pool_draws_per_game():
    need("stable_baselines3")
    from sos_soccer_env.rl.sb3 import OpponentPool, SharedTeamVecEnv

    pool = OpponentPool(max_size=3)
    for name in ("still", "chase", "random", "still"):
        pool.add(load_policy(name, normalize=True))
    assert len(pool) == 3 and pool.policies[0].name == "still"  # first kept
    env = SharedTeamVecEnv(4, opponent=pool, seed=1, max_cycles=3)
    env.reset()
    for _ in range(9):
        env.step(np.zeros((44, 4), np.float32))
    assert env.games_played == 12
    with pytest.raises(ValueError, match="empty"):
        OpponentPool().sample(np.random.default_rng())


# -- PPO -------------------------------------------------------------------------------


def test_short_ppo_run_saves_a_model_that_loads_as_a_policy(ppo_model, genome):
    from sos_soccer_env.teams.policies import PPOTeam

    run = json.loads((ppo_model / "run.json").read_text())
    assert run["timesteps"] >= 600 and run["env_options"]["normalize"] is True
    # The default reward preset: goals plus shaping (its own discount, 1), the ball's
    # progress at a fifth of a goal (rl/rewards.py, "scoring").
    assert run["reward"] == "scoring" and run["env_options"]["reward_mode"] == "goals"
    assert run["env_options"]["shaping"] == {"ball_progress": 0.2, "player_approach": 0.5,
                                             "gamma": 1.0}  # fmt: skip
    # A one-opponent run: the fixed opponent, no self-play stage.
    assert run["schedule"]["stage"] == "chase" and not run["schedule"]["promotions"]
    # The curves: an evaluation at the start and at the end against every ladder bot.
    curves = [json.loads(x) for x in (ppo_model / "curves.jsonl").read_text().splitlines()]
    assert {r["opponent"] for r in curves} == {"still", "random", "chase", "positional",
                                               "passing"}  # fmt: skip
    assert sorted({r["timesteps"] for r in curves})[0] < 600 <= curves[-1]["timesteps"]
    assert all(r["games"] == 2 * 10 and 0 <= r["win_rate"] <= 1 for r in curves)
    assert (ppo_model / "curves.png").stat().st_size > 10_000
    assert (ppo_model / "best_model.zip").is_file()
    assert list((ppo_model / "checkpoints").glob("ppo_*_steps.zip"))
    assert list((ppo_model / "tb").rglob("events.out.tfevents.*"))
    team = load_policy(f"ppo:{ppo_model / 'model.zip'}")
    assert isinstance(team, PPOTeam) and isinstance(team, Policy)
    env = sos_soccer_env.parallel_env()
    obs, _ = env.reset(seed=0)
    home = np.stack([obs[f"home_{i}"] for i in range(11)])
    team.reset(seed=0)
    acts = team.act(home)
    assert acts.shape == (11, 4) and acts.dtype == np.float32
    assert np.all(acts >= env.action_space("home_0").low)
    assert np.all(acts <= env.action_space("home_0").high)
    assert np.array_equal(acts, team.act(home))  # deterministic
    # Raw and normalized units describe the same actions.
    normalized = PPOTeam.load(ppo_model / "model.zip", normalize=True)
    np.testing.assert_allclose(
        denormalize_action(normalized.act(normalize_observation(home))), acts, atol=1e-3
    )
    # It plays a whole game as either side, against an evolved team.
    info = play_game(team, EvolvedTeam.load(genome), seed=1, max_cycles=30)
    assert info["cycles"] == 30
    info = play_game(EvolvedTeam.load(genome), team, seed=1, max_cycles=30)
    assert info["cycles"] == 30


def test_self_play_adds_snapshots_to_the_pool(tmp_path):
    need("stable_baselines3")
    need("torch")
    from sos_soccer_env.rl import baselines

    code = baselines.main(
        ["ppo", "--opponent", "self", "--timesteps", "400", "--out", str(tmp_path),
         "--num-matches", "1", "--n-steps", "16", "--batch-size", "88", "--n-epochs", "1",
         "--snapshot-every", "150", "--max-cycles", "10", "--no-progress"]
    )  # fmt: skip
    assert code == 0
    snapshots = sorted((tmp_path / "pool").glob("snapshot-*.zip"))
    assert len(snapshots) >= 2
    assert load_policy(f"ppo:{snapshots[0]}").act(np.zeros((11, 13), np.float32)).shape == (11, 4)
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["schedule"]["stage"] == "pfsp"  # self-play from the start
    assert {"self@0"} < set(run["schedule"]["opponents"])


def test_sb3_env_checker_accepts_the_team_env():
    need("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env

    check_env(sos_soccer_env.SoccerTeamEnv(opponent="chase", normalize=True), warn=False)


# -- the standard PettingZoo route -----------------------------------------------------


def test_picklable_parallel_env_round_trips_through_cloudpickle():
    """SuperSuit's concat_vec_envs_v1 copies the env with cloudpickle; the plain
    parallel_env() holds a Rust batch that cannot be pickled (see sos_soccer_env.rl.sb3)."""
    cloudpickle = need("cloudpickle")
    need("stable_baselines3")
    from sos_soccer_env.rl.sb3 import picklable_parallel_env

    env = picklable_parallel_env(normalize=True, max_cycles=7)
    copy = cloudpickle.loads(cloudpickle.dumps(env))
    assert copy.config == env.config and copy is not env
    obs, _ = copy.reset(seed=1)
    ref, _ = sos_soccer_env.parallel_env(normalize=True, max_cycles=7).reset(seed=1)
    assert all(np.array_equal(obs[a], ref[a]) for a in ref)


def test_supersuit_route_trains_ppo_for_a_few_hundred_steps():
    """pettingzoo_env_to_vec_env_v1 + concat_vec_envs_v1 into SB3 PPO, as documented:
    seeded through reset and set_random_seed, not PPO(seed=...), which calls
    VecEnv.seed(), missing on SuperSuit 3.11's ConcatVecEnv."""
    ss = need("supersuit")
    need("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.utils import set_random_seed

    from sos_soccer_env.rl.sb3 import picklable_parallel_env, supersuit_vec_env

    vec = ss.pettingzoo_env_to_vec_env_v1(picklable_parallel_env(normalize=True, max_cycles=10))
    vec = ss.concat_vec_envs_v1(vec, 2, num_cpus=0, base_class="stable_baselines3")
    assert vec.num_envs == 44
    assert vec.observation_space.shape == (13,) and vec.action_space.shape == (4,)
    vec.venv.reset(seed=0)
    set_random_seed(0)
    model = PPO("MlpPolicy", vec, n_steps=16, batch_size=176, n_epochs=1, device="cpu")
    model.learn(total_timesteps=700)  # 16 vector steps: past the end of a 10-cycle game
    assert model.num_timesteps >= 700
    actions, _ = model.predict(vec.reset(), deterministic=True)
    assert actions.shape == (44, 4)
    # The helper builds the same thing, seeded.
    first = supersuit_vec_env(2, seed=3, start_jitter=1.0).reset()
    again = supersuit_vec_env(2, seed=3, start_jitter=1.0).reset()
    assert first.shape == (44, 13) and np.array_equal(first, again)


# -- MAPPO -----------------------------------------------------------------------------


def test_mappo_rollout_samples_its_actions_and_their_log_probability():
    """The rollout must explore: TorchRL's actor plays the mean unless told to sample.
    With an actor whose outputs are all 0, an action is tanh(N(0, s)) with s =
    exp(log_std_init), and its log-probability is the Gaussian's of atanh(a) less
    log(1 - a^2), summed over the 4 outputs (the change of variables, by hand)."""
    torch = need("torch")
    need("torchrl")
    from tensordict import TensorDict

    from sos_soccer_env.rl.mappo import action_scale, sampling_policy
    from sos_soccer_env.teams.policies import mappo_actor_network

    actor = mappo_actor_network(8)
    with torch.no_grad():
        for p in actor.parameters():
            p.zero_()
    scale = action_scale(log_std_init=-1.0)
    policy = sampling_policy(actor, scale)
    # One spread for every state: a parameter of its own, not an output of the actor.
    assert [tuple(p.shape) for p in scale.parameters()] == [(4,)]
    torch.manual_seed(0)
    td = TensorDict({"players": {"observation": torch.zeros(2000, 11, 13)}}, batch_size=[2000])
    with torch.no_grad():
        policy(td)
    a = td["players", "action"].double()
    assert a.shape == (2000, 11, 4) and bool((a.abs() < 1).all())
    pre = torch.atanh(a.clamp(-1 + 1e-7, 1 - 1e-7))
    s = float(np.exp(-1.0))
    assert abs(float(pre.mean())) < 0.01  # 88 000 draws: the mean's error is about 0.001
    assert float(pre.std()) == pytest.approx(s, rel=0.02)
    by_hand = (-0.5 * (pre / s) ** 2 - np.log(s * np.sqrt(2 * np.pi))
               - torch.log1p(-a**2)).sum(-1)  # fmt: skip
    logp = td["players", "action_log_prob"].double()
    assert logp.shape == (2000, 11)
    assert torch.allclose(logp, by_hand, atol=1e-3)
    # The spread is the same whatever the player sees.
    td = TensorDict({"players": {"observation": torch.randn(5, 11, 13)}}, batch_size=[5])
    with torch.no_grad():
        policy(td)
    assert torch.allclose(td["players", "scale"], torch.full((5, 11, 4), s))


def test_short_mappo_run_writes_a_model_curves_and_plays(tmp_path):
    need("torch")
    need("torchrl")
    from sos_soccer_env.rl import baselines
    from sos_soccer_env.teams.policies import MAPPOTeam

    code = baselines.main(
        ["train", "--algo", "mappo", "--opponents", "still,chase", "--promote-window", "2",
         "--timesteps", "1500", "--seed", "1", "--out", str(tmp_path), "--num-matches", "2",
         "--n-steps", "20", "--batch-size", "110", "--n-epochs", "1", "--max-cycles", "20",
         "--eval-every", "800", "--eval-seeds", "2", "--eval-opponents", "still,chase",
         "--snapshot-every", "500", "--no-progress"]
    )  # fmt: skip
    assert code == 0
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["algo"] == "mappo" and run["timesteps"] >= 1500
    assert run["mappo"]["state_size"] == 22 * 6 + 5
    curves = baselines.read_curves(tmp_path / "curves.jsonl")
    assert len({r["timesteps"] for r in curves}) >= 3  # 0, 880, and the final one
    assert list((tmp_path / "tb").rglob("events.out.tfevents.*"))
    team = load_policy(f"mappo:{tmp_path / 'best_model.pt'}")
    assert isinstance(team, MAPPOTeam) and isinstance(team, Policy)
    assert play_game(team, load_policy("chase"), seed=3, max_cycles=20)["cycles"] == 20
    obs = np.random.default_rng(0).uniform(-1, 1, (11, 13)).astype(np.float32)
    a = MAPPOTeam.load(tmp_path / "model.pt", normalize=True).act(obs)
    assert a.shape == (11, 4) and np.all(np.abs(a) <= 1.0)
    # A model of the earlier actor (8 outputs: the means, then a raw scale each) still
    # plays its means: the committed warm-started MAPPO's clone of chase.
    old = MAPPOTeam.load(Path(__file__).resolve().parents[1] / "docs" / "models" / "mappo-warm"
                         / "best_model.pt")  # fmt: skip
    assert old.actor[-1].out_features == 8 and team.actor[-1].out_features == 4
    assert play_game(old, load_policy("still"), seed=3, max_cycles=300)["score"]["home"] >= 1
    (tmp_path / "junk.pt").write_bytes(b"not a model")
    with pytest.raises(ValueError, match="is not a MAPPO model"):
        load_policy(f"mappo:{tmp_path / 'junk.pt'}")
    with pytest.raises(ValueError, match="does not exist"):
        load_policy(f"mappo:{tmp_path / 'missing.pt'}")


def test_baselines_reject_bad_arguments(capsys):
    from sos_soccer_env.rl import baselines

    assert baselines.main(["train", "--timesteps", "0"]) == 2
    assert "--timesteps must be >= 1" in capsys.readouterr().err
    assert baselines.main(["train", "--gamma", "1.5"]) == 2
    assert "--gamma must be in [0, 1]" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        baselines.main(["train", "--reward", "nope"])
    assert "invalid choice: 'nope'" in capsys.readouterr().err


def test_a_missing_opponent_file_and_an_interrupt_are_one_line_each(tmp_path, monkeypatch, capsys):
    need("stable_baselines3")
    from sos_soccer_env.rl import baselines

    missing = tmp_path / "nowhere.json"
    command = ["train", "--opponents", f"still,evolved:{missing}", "--timesteps", "100",
               "--out", str(tmp_path / "run")]  # fmt: skip
    assert baselines.main(command) == 2
    err = capsys.readouterr().err
    assert f"genome file {missing} does not exist" in err and "Traceback" not in err

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(baselines, "train", interrupted)
    assert baselines.main(["train", "--out", str(tmp_path / "run")]) == 130
    expected = f"interrupted; `sos-baselines train --resume {tmp_path / 'run'}`"
    assert expected in capsys.readouterr().err


@pytest.mark.parametrize("algo", ["ippo", "mappo"])
def test_a_run_stopped_by_its_budget_resumes_where_it_stopped(tmp_path, algo, capsys):
    """A run cut at timesteps T goes on from its last evaluation with --resume: the
    timesteps, curves, games and the opponent schedule continue (the ladder's first
    rung passed in the first sitting stays passed), and only the budget may change."""
    pytest.importorskip("stable_baselines3")
    if algo == "mappo":
        pytest.importorskip("torchrl")
    from sos_soccer_env.rl import baselines

    out = tmp_path / "run"
    common = ["--num-matches", "2", "--n-steps", "20", "--batch-size", "110", "--n-epochs",
              "1", "--max-cycles", "20", "--eval-every", "440", "--eval-seeds", "1",
              "--eval-opponents", "still", "--snapshot-every", "440", "--no-progress"]  # fmt: skip
    first = ["train", "--algo", algo, "--opponents", "still,chase", "--promote-window", "1",
             "--promote-at", "0.01", "--timesteps", "880", "--seed", "3",
             "--out", str(out)]  # fmt: skip
    assert baselines.main(first + common) == 0
    run1 = json.loads((out / "run.json").read_text())
    state1 = json.loads((out / "resume.json").read_text())
    assert state1["timesteps"] == run1["timesteps"] >= 880
    curves1 = (out / "curves.jsonl").read_text().splitlines()
    # A flag other than the budget is refused, and changes nothing.
    assert baselines.main(["train", "--resume", str(out), "--seed", "4"]) == 2
    assert json.loads((out / "resume.json").read_text()) == state1
    assert baselines.main(["train", "--resume", str(tmp_path / "nothing")]) == 2
    # Going on to twice the timesteps.
    assert baselines.main(["train", "--resume", str(out), "--timesteps", "1760"]) == 0
    run2 = json.loads((out / "run.json").read_text())
    assert run2["timesteps"] >= 1760 > run1["timesteps"]
    assert run2["games"] >= run1["games"]
    curves2 = (out / "curves.jsonl").read_text().splitlines()
    assert curves2[: len(curves1)] == curves1  # the first sitting's curve is kept
    steps = [json.loads(x)["timesteps"] for x in curves2]
    assert steps == sorted(steps) and steps[-1] == run2["timesteps"]
    # The schedule went on: the record against still kept growing, not restarted.
    still1 = run1["schedule"]["opponents"]["still"]["games"]
    assert run2["schedule"]["opponents"]["still"]["games"] >= still1 > 0
    assert run2["schedule"]["promotions"][: len(run1["schedule"]["promotions"])] == run1[
        "schedule"]["promotions"]  # fmt: skip
    passed = [p["passed"] for p in run2["schedule"]["promotions"]]
    assert passed.count("still") == 1  # passed once, in the first sitting
    assert run2["algo"] == algo and run2["seed"] == 3
    if algo == "mappo":
        import torch

        state2 = json.loads((out / "resume.json").read_text())
        saved = torch.load(out / state2["model"], weights_only=True)
        # The spread is trained (in the optimizer) and saved: no longer its initial e^-1.
        log_std = saved["scale"]["state_independent_scale"]
        assert log_std.shape == (4,) and not torch.allclose(log_std, torch.full((4,), -1.0))
        # A sitting written by the earlier MAPPO (no learned spread) is refused, untouched.
        del saved["scale"]
        torch.save(saved, out / state2["model"])
        files = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
        capsys.readouterr()
        assert baselines.main(["train", "--resume", str(out), "--timesteps", "2640"]) == 2
        assert "written by an earlier MAPPO" in capsys.readouterr().err
        assert {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()} == files


def test_the_training_benchmark_reports_each_recipes_throughput_and_its_parts(capsys):
    need("stable_baselines3")
    need("torchrl")
    import importlib.util

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_train.py"
    spec = importlib.util.spec_from_file_location("bench_train", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    # The quick mode: one rollout each, 4 matches x 11 players x 32 cycles.
    argv = ["--quick", "--timesteps", "1000", "--repeats", "1", "--recipes", "ippo,mappo"]
    results = bench.main(argv)
    for name in ("ippo", "mappo"):
        (run,) = results[name]
        assert run["timesteps"] == 4 * 11 * 32
        parts = run["env_step_s"] + run["policy_and_buffers_s"] + run["update_s"]
        # The throughput is the player-steps over the training time, which these parts make
        # up (each part rounded to 0.01 s, the rate to 1 player-step/s).
        training_s = run["timesteps"] / run["player_steps_per_s"]
        assert parts == pytest.approx(training_s, abs=0.016)
        assert min(run["env_step_s"], run["policy_and_buffers_s"], run["update_s"]) >= 0
    table = capsys.readouterr().out
    assert "| ippo |" in table and "| mappo |" in table
    with pytest.raises(SystemExit, match="unknown recipe"):
        bench.main(["--recipes", "ippo,sac"])


@pytest.mark.parametrize(
    "spec, won_by_fitness, goals",
    [
        ("ppo:docs/models/ippo-scoring/best_model.zip", 21, (7, 7)),
        ("mappo:docs/models/mappo-scoring/best_model.pt", 29, (30, 18)),
        ("mappo:docs/models/mappo-restarts/best_model-s2.pt", 34, (40, 11)),
        ("ppo:docs/models/ippo-restarts/best_model-s0.zip", 27, (9, 6)),
    ],
)
def test_committed_models_replay_their_documented_games_against_chase(spec, won_by_fitness, goals):
    """The 40 league games against chase that docs/models/*/README.md quote
    (seeds 90000-90019, both sides, noise on, 1 m jitter). A game is a pure function of
    its seed and actions, but a network's actions are not the same to the last bit on
    every torch build and CPU, and a game amplifies a last-bit difference: on torch
    2.16.0 (AMD EPYC, AVX2; the figures were made on 2026-12-17's machine and torch)
    IPPO's model won 25 (9:9) where the README says 21 (7:7), MAPPO's 28 (28:20) for
    29 (30:18). So the replay must land within 6 wins (about 2 standard deviations of a
    40-game rate) and 8 goals of goal difference of the documented games: a model that
    loads or normalizes wrongly loses nearly all of them. The actions on fixed
    observations are checked more tightly below."""
    need("stable_baselines3" if spec.startswith("ppo:") else "torch")
    from sos_soccer_env.study.league import LEAGUE_OPTIONS, play_games

    root = Path(__file__).resolve().parents[1]
    prefix, path = spec.split(":", 1)
    model, chase = load_policy(f"{prefix}:{root / path}"), load_policy("chase")
    seeds = range(90000, 90020)
    games = [(model, chase, s) for s in seeds] + [(chase, model, s) for s in seeds]
    results = play_games(games, **LEAGUE_OPTIONS, max_cycles=300)
    won = goals_for = goals_against = 0
    for k, r in enumerate(results):
        me = 0 if k < len(seeds) else 1
        won += r["fitness"][me] > r["fitness"][1 - me]
        goals_for += r["score"][me]
        goals_against += r["score"][1 - me]
    assert abs(won - won_by_fitness) <= 6, (won, won_by_fitness)
    assert abs((goals_for - goals_against) - (goals[0] - goals[1])) <= 8, (goals_for, goals_against)


@pytest.mark.parametrize(
    "spec",
    [
        "ppo:docs/models/ippo-scoring/best_model.zip",
        "mappo:docs/models/mappo-scoring/best_model.pt",
        "mappo:docs/models/mappo-restarts/best_model-s2.pt",
        "ppo:docs/models/ippo-restarts/best_model-s0.zip",
    ],
)
def test_committed_models_map_observations_to_their_recorded_actions(spec):
    """Without a game to amplify last-bit differences, a committed model's actions on
    fixed observations match those recorded (tests/data/committed_model_actions.json)
    to 1e-3 in the env's units (the actions are up to 100): a model loaded, normalized
    or squashed differently fails this at once."""
    need("stable_baselines3" if spec.startswith("ppo:") else "torch")
    root = Path(__file__).resolve().parents[1]
    recorded = json.loads((root / "tests" / "data" / "committed_model_actions.json").read_text())
    obs = np.random.default_rng(0).uniform(-1, 1, (3, 11, 13)).astype(np.float32)
    prefix, path = spec.split(":", 1)
    team = load_policy(f"{prefix}:{root / path}")
    team.reset(0)
    actions = np.stack([team.act(o) for o in obs])
    np.testing.assert_allclose(actions, np.array(recorded["actions"][spec]), rtol=0, atol=1e-3)


def test_run_progress_is_the_further_of_timesteps_and_training_time():
    from sos_soccer_env.rl.learning_rate import LearningRate, run_progress

    assert run_progress(250, 1000, 0.0, None) == 0.25
    assert run_progress(250, 1000, 900.0, 1800.0) == 0.5  # the clock is further
    assert run_progress(750, 1000, 900.0, 1800.0) == 0.75  # the steps are
    assert run_progress(1200, 1000, 0.0, None) == 1.0  # the last rollout overshoots
    rate = LearningRate(3e-4, "linear")
    assert rate.update(0.25) == pytest.approx(2.25e-4) and rate(0.9) == pytest.approx(2.25e-4)
    assert rate.update(1.0) == 0.0
    assert LearningRate(3e-4).update(0.5) == 3e-4  # constant
    # By the run's own limits: 300 of 1000 steps, 900 of 1800 s: half done.
    assert LearningRate(3e-4, "linear", 1000, 1800.0).at(300, 900.0) == pytest.approx(1.5e-4)
    assert LearningRate(3e-4, "linear", 1000).at(300, 900.0) == pytest.approx(2.1e-4)
    with pytest.raises(ValueError, match="--lr-schedule must be one of constant, linear"):
        LearningRate(3e-4, "cosine")


@pytest.mark.parametrize("algo", ["ippo", "mappo"])
def test_a_linear_learning_rate_falls_with_the_runs_progress_before_each_update(tmp_path, algo):
    """Three rollouts of 2 x 11 x 20 player-steps in a run of 1320: the updates' rate
    is 1e-3 x (1 - 440 k / 1320) by the steps before each, k = 0, 1, 2, as the
    optimizer was set (logged)."""
    need("stable_baselines3")
    need("tensorboard")
    if algo == "mappo":
        need("torchrl")
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from sos_soccer_env.rl import baselines

    code = baselines.main(
        ["train", "--algo", algo, "--opponent", "still", "--timesteps", "1320", "--seed", "1",
         "--out", str(tmp_path), "--num-matches", "2", "--n-steps", "20", "--batch-size",
         "110", "--n-epochs", "1", "--max-cycles", "20", "--eval-every", "100000",
         "--eval-seeds", "1", "--eval-opponents", "still", "--learning-rate", "1e-3",
         "--lr-schedule", "linear", "--no-progress"]
    )  # fmt: skip
    assert code == 0
    rates = []
    for events in sorted((tmp_path / "tb").rglob("events.out.tfevents.*")):
        acc = EventAccumulator(str(events))
        acc.Reload()
        if "train/learning_rate" in acc.Tags()["scalars"]:
            rates += [e.value for e in acc.Scalars("train/learning_rate")]
    expected = [1e-3, 1e-3 * 2 / 3, 1e-3 / 3]
    if algo == "ippo":
        # SB3 writes an update's record with the next rollout's: the last one is in
        # the saved optimizer instead.
        from stable_baselines3 import PPO

        model = PPO.load(tmp_path / "model.zip", device="cpu")
        rates.append(model.policy.optimizer.param_groups[0]["lr"])
    assert rates == pytest.approx(expected, abs=1e-9)
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["ppo" if algo == "ippo" else "mappo"]["lr_schedule"] == "linear"


def test_restarts_run_two_real_attempts_at_once_and_keep_the_better(tmp_path, capsys):
    """Two tiny MAPPO attempts in one round, each a train process with its own
    SeedSequence seed and the train options given; the kept model is the better
    attempt's; the same command again runs nothing."""
    need("torch")
    need("torchrl")
    from sos_soccer_env.rl import baselines, restarts

    out = tmp_path / "race"
    command = ["restarts", "--attempts", "2", "--parallel", "2", "--seed", "5", "--out",
               str(out), "--algo", "mappo", "--opponents", "still", "--no-self-play",
               "--timesteps", "1200", "--num-matches", "2", "--n-steps", "20", "--batch-size",
               "110", "--n-epochs", "1", "--max-cycles", "20", "--eval-every", "440",
               "--eval-seeds", "2", "--eval-opponents", "still,chase"]  # fmt: skip
    assert baselines.main(command) == 0
    record = json.loads((out / "restarts.json").read_text())
    runs = [json.loads((out / f"attempt-{k}" / "run.json").read_text()) for k in (0, 1)]
    seeds = [r["seed"] for r in runs]
    assert seeds == [a["seed"] for a in record["attempts"]] == restarts.attempt_seeds(5, 2)
    assert len(set(seeds)) == 2 and not set(seeds) & set(restarts.attempt_seeds(6, 2))
    assert all(0 <= s < 2**31 for s in seeds)
    assert all(r["num_matches"] == 2 and r["algo"] == "mappo" for r in runs)
    assert record["rounds_this_sitting"] == 1  # both in one round
    scores = [r["best_eval_score"] for r in runs]
    chosen = 1 if scores[1] > scores[0] else 0
    assert record["chosen"] == chosen
    kept = (out / f"attempt-{chosen}" / "best_model.pt").read_bytes()
    assert (out / "best_model.pt").read_bytes() == kept
    assert isinstance(load_policy(f"mappo:{out / 'best_model.pt'}"), Policy)
    assert baselines.main(command) == 0
    assert json.loads((out / "restarts.json").read_text())["rounds_this_sitting"] == 0


def test_restarts_rounds_stop_rule_failures_and_refusals(tmp_path, monkeypatch, capsys):
    """With stand-in attempts that write a chosen score (no training): rounds of
    --parallel, no round after --stop-at is reached, the best kept (the first on a
    tie), more rounds when --stop-at is raised, a failed attempt reported and run
    again, and refused calls that change nothing."""
    need("torch")
    import sys

    from sos_soccer_env.rl import files, restarts

    plan: dict[int, object] = {}

    def stand_in(out, k, seed, train_argv, can_resume=True):
        script = f"""
import json, os, pathlib, sys
run = pathlib.Path({str(out / f"attempt-{k}")!r})
run.mkdir(parents=True, exist_ok=True)
if {plan[k]!r} == "fail":
    print("Traceback ...", file=sys.stderr)
    print("ValueError: a stand-in failure", file=sys.stderr)
    sys.exit(3)
(run / "best_model.pt").write_bytes(b"model {k}")
(run / "run.json").write_text(json.dumps({{"seed": {seed}, "best_eval_score": {plan[k]!r},
    "last_eval": [], "timesteps": 1, "wall_s": 0.1, "threads": os.environ["OMP_NUM_THREADS"]}}))
"""
        return [sys.executable, "-c", script]

    monkeypatch.setattr(restarts, "attempt_command", stand_in)
    out = tmp_path / "r"
    base = ["--parallel", "2", "--seed", "2", "--out", str(out), "--algo", "mappo",
            "--threads", "3"]  # fmt: skip
    plan.update({0: 0.3, 1: 0.75, 2: 0.75, 3: 0.9})
    assert restarts.main(["--attempts", "4", "--stop-at", "0.7", *base]) == 0
    record = json.loads((out / "restarts.json").read_text())
    assert [a["ran"] for a in record["attempts"]] == [True, True, False, False]
    assert record["chosen"] == 1 and (out / "best_model.pt").read_bytes() == b"model 1"
    assert json.loads((out / "attempt-0" / "run.json").read_text())["threads"] == "3"
    assert [a["seed"] for a in record["attempts"]] == restarts.attempt_seeds(2, 4)
    # A higher bar: the second round runs; 2 ties 1 at 0.75 and 3 is better.
    assert restarts.main(["--attempts", "4", "--stop-at", "0.95", *base]) == 0
    record = json.loads((out / "restarts.json").read_text())
    assert record["rounds_this_sitting"] == 1 and record["chosen"] == 3
    assert all(a["ran"] for a in record["attempts"])
    # As if attempt 3 had scored 0.75 too: three tie, the first of them is kept.
    run3 = json.loads((out / "attempt-3" / "run.json").read_text())
    (out / "attempt-3" / "run.json").write_text(json.dumps(run3 | {"best_eval_score": 0.75}))
    assert restarts.main(["--attempts", "4", "--stop-at", "0.95", *base]) == 0
    assert json.loads((out / "restarts.json").read_text())["chosen"] == 1
    capsys.readouterr()
    # Refused, nothing written: other train options or seed once attempts exist, a
    # negative seed, a second command while one holds the lock.
    settings = (out / "restarts-args.json").read_bytes()
    assert restarts.main(["--attempts", "4", *base, "--n-epochs", "3"]) == 2
    err = capsys.readouterr().err
    assert "another seed or other train options" in err and "--n-epochs: stored 2, given 3" in err
    assert restarts.main(["--attempts", "4", *base[:3], "3", *base[4:]]) == 2
    assert "--seed: stored 2, given 3" in capsys.readouterr().err
    # The budget too: a resumed attempt would keep its old one.
    assert restarts.main(["--attempts", "4", *base, "--time-budget", "5"]) == 2
    assert "--time-budget: stored None, given 5.0" in capsys.readouterr().err
    # Fewer attempts than have run: the best would be chosen over some of them only.
    assert restarts.main(["--attempts", "3", *base]) == 2
    assert "--attempts must be at least 4 (given 3)" in capsys.readouterr().err
    assert (out / "restarts-args.json").read_bytes() == settings
    assert restarts.main(["--seed", "-1", "--out", str(tmp_path / "neg")]) == 2
    assert "--seed must be >= 0" in capsys.readouterr().err
    assert not (tmp_path / "neg").exists()
    for bad, message in [(["--attempts", "0"], "--attempts and --parallel must be >= 1"),
                         (["--stop-at", "2"], "--stop-at is a score in (0, 1]"),
                         (["--resume", str(out)], "--resume is set by the restarts command"),
                         (["--ou", "x"], "--out is set by the restarts command"),
                         (["--timesteps", "0"], "--timesteps must be >= 1"),
                         (["--eval-opponents", "still,nosuchbot"],
                          "--eval-opponents 'nosuchbot': unknown policy 'nosuchbot'"),
                         (["--opponents", f"evolved:{tmp_path / 'none.json'}"],
                          f"genome file {tmp_path / 'none.json'} does not exist")]:  # fmt: skip
        assert restarts.main(["--out", str(tmp_path / "bad"), *bad]) == 2
        assert message in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()
    with files.lock_directory(out, "test"):  # the lock of a command running on out
        assert restarts.main(["--attempts", "4", *base]) == 2
        assert f"{out} is in use by another sos-baselines restarts command" in (
            capsys.readouterr().err
        )
    # A failing attempt: exit code 1 naming it; the finished one is kept and recorded.
    fail_out = tmp_path / "f"
    plan.update({0: 0.4, 1: "fail"})
    args = ["--attempts", "2", "--out", str(fail_out), "--algo", "mappo"]
    assert restarts.main(args) == 1
    assert "attempt 1 exited with 3: ValueError: a stand-in failure" in capsys.readouterr().err
    assert json.loads((fail_out / "restarts.json").read_text())["chosen"] == 0
    plan[1] = 0.6  # run again: only the failed one runs, and is now the best
    assert restarts.main(args) == 0
    record = json.loads((fail_out / "restarts.json").read_text())
    assert record["chosen"] == 1 and record["rounds_this_sitting"] == 1
    # Interrupted (Ctrl-C): a line saying how to go on, not a traceback.
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(restarts, "run_attempts", interrupted)
    assert restarts.main(args) == 130
    assert "interrupted; the same command again goes on" in capsys.readouterr().err


def test_restarts_resume_an_attempt_that_stopped_after_an_evaluation(tmp_path):
    from sos_soccer_env.rl import restarts

    run = tmp_path / "attempt-0"
    run.mkdir()
    (run / "resume.json").write_text("{}")
    command = restarts.attempt_command(tmp_path, 0, 11, ["--algo", "mappo"])
    assert command[-4:] == ["train", "--resume", str(run), "--no-progress"]
    # One that cannot resume (a warm start) starts again, its partial state cleared.
    command = restarts.attempt_command(tmp_path, 0, 11, ["--algo", "mappo"], can_resume=False)
    assert command[-7:] == ["--algo", "mappo", "--seed", "11", "--out", str(run),
                            "--no-progress"]  # fmt: skip
    assert not run.exists()


def test_train_help_shows_each_default_once_and_none_for_unset_options():
    import contextlib
    import io
    import re

    from sos_soccer_env.rl import baselines

    text = io.StringIO()
    with contextlib.redirect_stdout(text), pytest.raises(SystemExit):
        baselines.main(["train", "--help"])
    # One block an option: its flags, then its help wrapped over the next lines.
    blocks = {}
    for block in re.split(r"\n(?=  -)", text.getvalue().split("options:", 1)[1].strip("\n")):
        flag = block.split()[0].rstrip(",")
        blocks[flag] = " ".join(block.split())
    # The PPO settings docs/rl-baselines.md section 3 documents, the algorithm, reward,
    # evaluation interval and seed, and zeros (0 == False, yet a default to show).
    expected = {"--algo": "ippo", "--reward": "scoring", "--num-matches": "128",
                "--n-steps": "32", "--n-epochs": "2", "--batch-size": "11264",
                "--eval-every": "1000000", "--seed": "0", "--ent-coef": "0.0"}  # fmt: skip
    for flag, value in expected.items():
        assert blocks[flag].count("(default:") == 1, blocks[flag]
        assert f"(default: {value})" in blocks[flag], blocks[flag]
    # Options without a default say none, and a switch does not say False.
    for flag in ("--opponent", "--time-budget", "--target-kl", "--resume", "--no-progress"):
        assert "(default:" not in blocks[flag], blocks[flag]


@pytest.mark.parametrize("algo", ["ippo", "mappo"])
def test_train_ends_with_a_short_summary_and_no_warning_a_user_cannot_act_on(
    tmp_path, capsys, algo
):
    """train printed run.json whole (some 160 lines of JSON) after its progress bar, and
    MAPPO a TorchRL UserWarning about its advantage normalization."""
    import warnings

    need("stable_baselines3")
    need("torch")
    if algo == "mappo":
        need("torchrl")
    from sos_soccer_env.rl import baselines

    out = tmp_path / "run"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        code = baselines.main(
            ["train", "--algo", algo, "--opponent", "still", "--timesteps", "300",
             "--num-matches", "2", "--n-steps", "16", "--batch-size", "88", "--n-epochs", "1",
             "--max-cycles", "20", "--eval-every", "200", "--eval-seeds", "1",
             "--eval-opponents", "still", "--out", str(out), "--no-progress"]
        )  # fmt: skip
    assert code == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 3 and not any(line.lstrip().startswith(("{", '"')) for line in lines)
    assert lines[0].startswith(f"sos-baselines: {algo} trained ")
    assert "win rate by fitness: still " in lines[1]
    assert lines[2].endswith(f"every figure: {out / 'run.json'}")
    assert not [w for w in caught if "advantage normalization" in str(w.message)]


def test_restarts_ends_with_a_line_an_attempt_not_the_record_as_json(tmp_path, monkeypatch,
                                                                     capsys):  # fmt: skip
    """restarts printed restarts.json whole (some 150 lines of JSON for two attempts)."""
    need("torch")
    import sys

    from sos_soccer_env.rl import restarts

    def stand_in(out, k, seed, train_argv, can_resume=True):
        script = f"""
import json, pathlib
run = pathlib.Path({str(out / f"attempt-{k}")!r})
run.mkdir(parents=True, exist_ok=True)
(run / "best_model.pt").write_bytes(b"model")
(run / "run.json").write_text(json.dumps({{"seed": {seed}, "best_eval_score": {(2 + k) / 10},
    "last_eval": [], "timesteps": 1, "wall_s": 0.1}}))
"""
        return [sys.executable, "-c", script]

    monkeypatch.setattr(restarts, "attempt_command", stand_in)
    out = tmp_path / "r"
    assert restarts.main(["--attempts", "2", "--seed", "2", "--out", str(out),
                          "--algo", "mappo"]) == 0  # fmt: skip
    lines = capsys.readouterr().out.splitlines()
    seeds = restarts.attempt_seeds(2, 2)
    assert lines == [
        lines[0],
        f"attempt 0 (seed {seeds[0]}): best evaluation score 0.2",
        f"attempt 1 (seed {seeds[1]}): best evaluation score 0.3",
        f"kept attempt 1: {out / 'best_model.pt'}; every figure: {out / 'restarts.json'}",
    ]
    assert lines[0].startswith("sos-baselines restarts: 2 of 2 attempts trained, 1 round in ")

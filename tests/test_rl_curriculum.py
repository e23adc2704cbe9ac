"""``sos-baselines train --curriculum`` (rl/curriculum.py, issue 40): the academy's
scenarios before the run's own game, a stage passed by a check after an evaluation.

The runs are tiny (16-unit networks, a 1 v 1 penalty of at most 50 cycles, the run's
own game 20 cycles long) so each takes seconds; the stage changes they record are
checked against the check games played again here, one by one through the game loop
(``play_game``), with a frozen copy of the policy each check played.
"""

import copy
import json

import pytest

from sos_soccer_env.envs.parallel import play_game
from sos_soccer_env.teams.policies import load_policy

pytest.importorskip("stable_baselines3")

PENALTY = "penalty-empty-goal"  # 1 v 1 against `still`, the learner home

#: Small and quick; MAPPO scores its penalties within a few thousand player-steps.
COMMON = ["--num-matches", "32", "--n-steps", "25", "--batch-size", "400", "--hidden", "16",
          "--eval-every", "2000", "--eval-seeds", "1", "--eval-opponents", "still",
          "--max-cycles", "20", "--snapshot-every", "100000", "--no-progress"]  # fmt: skip
SETTINGS = {
    "mappo": ["--n-epochs", "4", "--learning-rate", "3e-3", "--seed", "1"],
    # IPPO learns the penalty later: more passes, the stronger ball-progress shaping.
    "ippo": ["--n-epochs", "10", "--learning-rate", "3e-3", "--reward", "progress",
             "--num-matches", "64", "--eval-every", "3000", "--seed", "4"],
}  # fmt: skip


def need(algo: str) -> None:
    if algo == "mappo":
        pytest.importorskip("torchrl")


@pytest.fixture
def recorded(monkeypatch):
    """Every env a run builds (its scenario, learner players, side, seed) and a frozen
    copy of the policy of every curriculum check, in order."""
    from sos_soccer_env.rl.curriculum import Curriculum
    from sos_soccer_env.rl.sb3 import SharedTeamVecEnv

    envs, policies = [], []
    init, check = SharedTeamVecEnv.__init__, Curriculum.check

    def recording_init(self, num_matches, opponent="chase", learner_side="home", seed=None,
                       whistle="termination", **options):  # fmt: skip
        init(self, num_matches, opponent, learner_side, seed, whistle, **options)
        envs.append((options.get("scenario"), self.players_per_team, learner_side, seed))

    def recording_check(self, learner, timesteps):
        policies.append(copy.deepcopy(learner))
        return check(self, learner, timesteps)

    monkeypatch.setattr(SharedTeamVecEnv, "__init__", recording_init)
    monkeypatch.setattr(Curriculum, "check", recording_check)
    return envs, policies


def replayed_successes(policy, check: dict) -> int:
    """The check's games again, one at a time: the policy home against the scenario's
    bot on the check's seeds; a success is a lead on goals when the episode ends."""
    bot = load_policy("still")
    successes = 0
    for seed in range(check["first_seed"], check["first_seed"] + check["games"]):
        result = play_game(policy, bot, seed=seed, scenario=check["scenario"], noise=True)
        successes += result["score"]["home"] > result["score"]["away"]
    return successes


@pytest.mark.parametrize("algo", ["ippo", "mappo"])
def test_the_stage_changes_recorded_are_those_of_the_check_games_replayed(
    tmp_path, algo, recorded, capsys
):
    need(algo)
    from sos_soccer_env.rl import baselines
    from sos_soccer_env.rl.curriculum import CHECK_FIRST_SEED, MAX_CHECK_GAMES

    envs, policies = recorded
    out = tmp_path / "run"
    argv = ["train", "--algo", algo, "--curriculum", f"{PENALTY},{PENALTY}",
            "--curriculum-success", "0.05", "--curriculum-games", "20",
            "--timesteps", "14000", "--out", str(out)]  # fmt: skip
    assert baselines.main(argv + COMMON + SETTINGS[algo]) == 0
    run = json.loads((out / "run.json").read_text())
    curriculum = run["curriculum"]
    checks = curriculum["checks"]
    assert len(checks) == len(policies) >= 2
    stage = 0
    for k, (check, policy) in enumerate(zip(checks, policies)):
        # Seeds of its own: none shared with another check or the evaluation (900 000 on).
        assert check["first_seed"] == CHECK_FIRST_SEED + k * MAX_CHECK_GAMES
        assert (check["stage"], check["scenario"], check["games"]) == (stage, PENALTY, 20)
        successes = replayed_successes(policy, check)
        assert check["successes"] == successes, k
        assert check["moved_on"] == (successes / 20 >= 0.05), k
        stage += check["moved_on"]
    # The stage changes are the checks that moved on. MAPPO passes both penalties in
    # this budget; IPPO does here too, but how soon depends on torch's arithmetic, so
    # what follows is read from the changes it made.
    changes = [c["timesteps"] for c in checks if c["moved_on"]]
    assert len(changes) == curriculum["stages_passed"] <= 2
    if algo == "mappo":
        assert len(changes) == 2
    done = len(changes) == 2
    assert curriculum["own_game_from"] == (changes[-1] if done else None)
    # A check after each of the curriculum's evaluations, at its timesteps.
    evaluations = [json.loads(line)["timesteps"] for line in open(out / "curves.jsonl")]
    last = changes[-1] if done else evaluations[-1]
    assert [c["timesteps"] for c in checks] == [t for t in evaluations if t <= last]
    # Each stage trained on its own env: the penalty's single player home, its games
    # drawn from the run's seed plus the timesteps at the change; then the full game.
    seed = run["seed"]
    expected = [(PENALTY, 1, "home", seed)]
    if changes:
        expected.append((PENALTY, 1, "home", seed + changes[0]))
    if done:
        expected.append((None, 11, "both", seed + changes[1]))
    assert envs == expected
    if algo == "mappo":  # a fresh critic for the full game's state (22 players)
        assert run["mappo"]["critic_inputs"] == run["mappo"]["state_size"] == 22 * 6 + 5
    assert run["timesteps"] >= 14000
    err_and_out = capsys.readouterr()
    assert (f"passed {PENALTY} (" in err_and_out.err) == bool(changes)
    summary = [line for line in err_and_out.out.splitlines() if line.startswith("curriculum:")]
    assert summary == [curriculum["summary"]]
    assert summary[0].startswith(f"curriculum: passed {len(changes)} of 2 stages")
    if done:
        assert summary[0].endswith(f"the run's own game from {changes[-1]:,} timesteps")


@pytest.mark.parametrize("algo", ["ippo", "mappo"])
def test_a_resumed_curriculum_goes_on_at_its_stage_and_refuses_another(
    tmp_path, algo, recorded, capsys
):
    need(algo)
    from sos_soccer_env.rl import baselines

    envs, _ = recorded
    out = tmp_path / "run"
    stages = f"{PENALTY},{PENALTY},empty-goal"
    argv = ["train", "--algo", algo, "--curriculum", stages, "--curriculum-success", "0.05",
            "--timesteps", "4000", "--out", str(out)]  # fmt: skip
    assert baselines.main(argv + COMMON + SETTINGS[algo]) == 0
    first = json.loads((out / "run.json").read_text())["curriculum"]
    state = json.loads((out / "resume.json").read_text())
    assert state["curriculum"]["checks"] == first["checks"]
    at = state["curriculum"]["stage"]
    if algo == "mappo":
        assert at == 1  # passed the first penalty at its last evaluation, at 4 000
    assert at < 3  # still in the curriculum: the empty goal (from the centre) is far
    scenario = stages.split(",")[at]
    # Another curriculum, or another bar, is refused before anything changes.
    for changed in (["--curriculum", PENALTY], ["--curriculum-success", "0.5"],
                    ["--curriculum-games", "5"]):  # fmt: skip
        capsys.readouterr()
        assert baselines.main(["train", "--resume", str(out)] + changed) == 2
        assert "differ from the stored run" in capsys.readouterr().err
        assert json.loads((out / "resume.json").read_text()) == state
    del envs[:]
    resumed = ["train", "--resume", str(out), "--timesteps", "8000", "--no-progress"]
    assert baselines.main(resumed) == 0
    # It went on with the stage it was at, its games drawn afresh from there.
    seed = json.loads((out / "args.json").read_text())["seed"]
    assert envs[0] == (scenario, 1, "home", seed + state["timesteps"])
    second = json.loads((out / "run.json").read_text())["curriculum"]
    assert second["checks"][: len(first["checks"])] == first["checks"]
    later = second["checks"][len(first["checks"]) :]
    # A resumed run's evaluation at the step count it stopped at is not checked again.
    assert later and later[0]["stage"] == at and later[0]["timesteps"] > state["timesteps"]
    steps = [c["timesteps"] for c in second["checks"]]
    assert len(set(steps)) == len(steps)
    seeds = [c["first_seed"] for c in second["checks"]]
    assert len(set(seeds)) == len(seeds)  # the checks' seeds go on, none played twice


@pytest.mark.parametrize(
    "flags, message",
    [
        (["--curriculum", "penalty-empty-goal,3v1"],
         "--curriculum: '3v1' is not a scenario; the scenarios are penalty-empty-goal, "),
        (["--curriculum", ","], "--curriculum needs scenario names"),
        (["--curriculum", PENALTY, "--curriculum-success", "0"],
         "--curriculum-success must be a share in (0, 1], got 0.0"),
        (["--curriculum", PENALTY, "--curriculum-success", "1.5"], "got 1.5"),
        (["--curriculum", PENALTY, "--curriculum-success", "nan"], "got nan"),
        (["--curriculum", PENALTY, "--curriculum-games", "0"],
         "--curriculum-games must be an integer in 1..=1000, got 0"),
        (["--curriculum", PENALTY, "--curriculum-games", "1001"], "got 1001"),
        (["--curriculum", PENALTY, "--warm-start", "chase"],
         "--warm-start does not go with --curriculum"),
        (["--curriculum-games", "0"], "--curriculum-games must be an integer in 1..=1000"),
        (["--curriculum-success", "2"], "--curriculum-success must be a share in (0, 1]"),
    ],
)  # fmt: skip
def test_bad_curriculum_options_are_one_line_and_write_nothing(tmp_path, capsys, flags,
                                                                message):  # fmt: skip
    from sos_soccer_env.rl import baselines

    out = tmp_path / "run"
    assert baselines.main(["train", "--out", str(out)] + flags) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert not out.exists()


def test_an_unknown_name_lists_every_scenario(capsys):
    import sos_soccer_env
    from sos_soccer_env.rl import baselines

    assert baselines.main(["train", "--curriculum", "nope"]) == 2
    assert ", ".join(sos_soccer_env.scenario_names()) in capsys.readouterr().err


def test_a_stage_change_keeps_the_ippo_model_on_an_env_of_another_size():
    import numpy as np
    import torch
    from stable_baselines3 import PPO

    from sos_soccer_env.rl.baselines import with_env
    from sos_soccer_env.rl.sb3 import SharedTeamVecEnv, SharedTeamVecMonitor

    penalty = SharedTeamVecEnv(4, opponent="still", scenario=PENALTY, seed=0)
    model = PPO("MlpPolicy", SharedTeamVecMonitor(penalty), n_steps=8, batch_size=16,
                n_epochs=1, policy_kwargs={"net_arch": [8, 8]}, device="cpu", seed=0)  # fmt: skip
    model.learn(64)
    full = SharedTeamVecEnv(4, opponent="still", learner_side="both", seed=1, max_cycles=20)
    moved = with_env(model, full)
    assert (moved.n_envs, moved.rollout_buffer.n_envs) == (44, 44)
    assert moved.num_timesteps == model.num_timesteps
    before, after = model.policy.state_dict(), moved.policy.state_dict()
    assert before.keys() == after.keys()
    assert all(torch.equal(before[k], after[k]) for k in before)
    # Adam's moments too: the update goes on where it was.
    old, new = model.policy.optimizer.state_dict(), moved.policy.optimizer.state_dict()
    assert old["state"].keys() == new["state"].keys() and old["state"]
    assert all(torch.equal(old["state"][i]["exp_avg"], new["state"][i]["exp_avg"])
               for i in old["state"])  # fmt: skip
    moved.learn(44 * 8, reset_num_timesteps=False)
    assert moved.num_timesteps == model.num_timesteps + 44 * 8
    assert np.isfinite(moved.policy.log_std.detach().numpy()).all()


def test_mappo_keeps_the_actor_s_adam_moments_and_starts_a_fresh_critic_without():
    pytest.importorskip("torchrl")
    import torch

    from sos_soccer_env.rl.mappo import (
        action_scale,
        carried_optimizer,
        critic_module,
        make_loss,
        sampling_policy,
    )
    from sos_soccer_env.teams.policies import mappo_actor_network

    actor, scale = mappo_actor_network(8), action_scale(-1.0)
    policy = sampling_policy(actor, scale)
    small = critic_module("team", 17, 1, 8, "termination")  # 1 v 1: 2 x 6 + 5 inputs
    loss = make_loss(policy, small, 0.0, 0.99, 0.95)
    optim = torch.optim.Adam(loss.parameters(), 1e-3)
    sum(p.sum() for p in loss.parameters()).backward()
    optim.step()
    large = critic_module("team", 137, 11, 8, "termination")  # 11 v 11
    moved = carried_optimizer(make_loss(policy, large, 0.0, 0.99, 0.95), optim)
    for p in [*actor.parameters(), *scale.parameters()]:
        assert moved.state[p] is optim.state[p] and moved.state[p]["step"] == 1
    assert all(p not in moved.state for p in large.parameters())
    assert moved.param_groups[0]["lr"] == 1e-3


def test_with_a_scenario_the_curriculum_comes_before_it(tmp_path, recorded):
    """``--scenario`` is then the run's own game: trained on after the curriculum, and
    evaluated throughout (its opponent, its learner's side)."""
    need("mappo")
    from sos_soccer_env.rl import baselines

    envs, _ = recorded
    out = tmp_path / "run"
    argv = ["train", "--algo", "mappo", "--curriculum", PENALTY, "--curriculum-success", "0.05",
            "--scenario", "3v1-keeper", "--timesteps", "6000", "--out", str(out)]  # fmt: skip
    common = [x for x in COMMON if x not in ("--eval-opponents", "still")]
    assert baselines.main(argv + common + SETTINGS["mappo"]) == 0
    run = json.loads((out / "run.json").read_text())
    (change,) = [c["timesteps"] for c in run["curriculum"]["checks"] if c["moved_on"]]
    assert envs == [(PENALTY, 1, "home", 1), ("3v1-keeper", 3, "home", 1 + change)]
    curves = [json.loads(line) for line in open(out / "curves.jsonl")]
    assert {r["opponent"] for r in curves} == {"positional"}  # the run's scenario's bot
    assert run["mappo"]["state_size"] == 5 * 6 + 5


def test_a_check_on_a_game_of_both_sides_alternates_them_on_seeds_of_its_own():
    from sos_soccer_env.rl.curriculum import CHECK_FIRST_SEED, Curriculum

    curriculum = Curriculum(["5v5-half", PENALTY], 0.5, 5, rewards={}, side="both")
    learner, bot = object(), object()
    games = curriculum.check_games(learner, bot)
    assert [g[0] is learner for g in games] == [True, False, True, False, True]
    assert [g[2] for g in games] == [CHECK_FIRST_SEED + i for i in range(5)]
    assert curriculum.options()["scenario"] == "5v5-half" and curriculum.opponent() == "chase"
    curriculum.stage = 1  # the penalty's rules fix the learner home
    assert all(g[0] is learner for g in curriculum.check_games(learner, bot))


def test_none_is_no_curriculum_and_a_step_count_is_checked_once():
    from types import SimpleNamespace

    from sos_soccer_env.rl.curriculum import Curriculum, check_args

    args = SimpleNamespace(curriculum=["none"], curriculum_success=0.8, curriculum_games=20,
                           warm_start=None)  # fmt: skip
    assert check_args(args) is None and args.curriculum is None
    curriculum = Curriculum([PENALTY], 0.5, 4, rewards={}, side="home")
    assert curriculum.due(0)
    curriculum.checks.append({"timesteps": 0, "moved_on": False})
    assert not curriculum.due(0) and curriculum.due(2000)
    curriculum.stage = 1  # passed: no more checks
    assert not curriculum.due(4000)

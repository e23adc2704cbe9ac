"""The academy's scenarios (docs/academy.md) in every env: agents, spaces, early ends,
success, determinism, and PettingZoo's and Gymnasium's own checks on each."""

import copy
import json
import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import api_test, parallel_api_test

import sos_soccer_env
from sos_soccer_env import _core

NAMES = sos_soccer_env.scenario_names()

#: Team sizes (home, away) of each scenario, as docs/academy.md lists them.
SIZES = {
    "penalty-empty-goal": (1, 1),
    "empty-goal": (1, 1),
    "run-to-score": (1, 1),
    "1v1-keeper": (1, 1),
    "3v1-keeper": (3, 2),
    "counterattack": (4, 3),
    "5v5-half": (5, 5),
    "full-game": (11, 11),
}


def test_eight_scenarios_easiest_first_with_their_sizes():
    assert NAMES[0] == "penalty-empty-goal" and NAMES[-1] == "full-game"
    assert sorted(NAMES) == sorted(SIZES)
    for name in NAMES:
        s = sos_soccer_env.get_scenario(name)
        assert s["name"] == name and s["learner"] == "home"
        assert s["opponent"] in sos_soccer_env.BOTS
        env = sos_soccer_env.parallel_env(scenario=name)
        home, away = SIZES[name]
        assert env.team_sizes == (home, away)
        assert env.possible_agents == [f"home_{i}" for i in range(home)] + [
            f"away_{i}" for i in range(away)
        ]
        obs, _ = env.reset(seed=1)
        assert len(obs) == home + away
        assert all(o.shape == (13,) for o in obs.values())
        assert env.state().shape == env.state_space.shape == ((home + away) * 5 + 7,)


def test_the_full_game_is_the_paper_config():
    paper = json.loads(_core.default_config_json())
    assert sos_soccer_env.get_scenario("full-game")["config"] == paper


def test_unknown_scenario_is_one_line_naming_them():
    with pytest.raises(ValueError, match=r'unknown scenario "3v1"; the scenarios are .*3v1-keeper'):
        sos_soccer_env.parallel_env(scenario="3v1")
    # An option that contradicts the scenario's start is refused, naming it.
    with pytest.raises(ValueError, match=r"start.home.*one \(x, y\) per player: 5"):
        sos_soccer_env.parallel_env(scenario="3v1-keeper", players_per_team=5)


def test_a_goal_by_the_learner_ends_the_penalty_as_a_success():
    # Chase for the learner: 3 m behind the ball on the penalty spot, it kicks at full
    # power straight at the goal's centre, 11 m away (the Rust test's hand reckoning).
    env = sos_soccer_env.parallel_env(scenario="penalty-empty-goal")
    chase = sos_soccer_env.make_bot("chase")
    obs, infos = env.reset(seed=4)
    assert infos["home_0"]["success"] == 0
    while env.agents:
        act = chase.act(np.stack([obs["home_0"]]))[0]
        obs, rew, term, trunc, infos = env.step({"home_0": act, "away_0": np.zeros(4)})
    assert infos["home_0"]["cycles"] < 50 and term == {"home_0": True, "away_0": True}
    assert infos["home_0"]["score"] == (1, 0) and infos["home_0"]["success"] == 1
    assert rew["home_0"] >= 1.0  # a goal is worth 1.0 in the fitness reward
    assert env.agents == [] and env._batch.early_end(0) == "goal"
    with pytest.raises(ValueError, match=r"the game is over \(ended early: goal\)"):
        env.step({"home_0": np.zeros(4), "away_0": np.zeros(4)})
    # A copy keeps the early end (the match's snapshot holds it).
    twin = copy.deepcopy(env)
    assert twin._batch.early_end(0) == "goal" and twin.result()["score"]["home"] == 1


def test_the_team_env_plays_the_learner_against_the_scenario_bot():
    env = sos_soccer_env.SoccerTeamEnv(scenario="3v1-keeper")
    assert env.team == "home" and env.opponent.name == "positional"
    assert env.observation_space.shape == (3, 13) and env.action_space.shape == (3, 4)
    obs, info = env.reset(seed=2)
    assert obs.shape == (3, 13) and info["success"] == 0
    # The other side: two players against three.
    away = sos_soccer_env.SoccerTeamEnv(scenario="3v1-keeper", team="away", opponent="still")
    assert away.observation_space.shape == (2, 13)
    obs, _ = away.reset(seed=2)
    _, _, terminated, _, info = away.step(np.zeros((2, 4), np.float32))
    assert not terminated and info["team"] == 1


def test_standing_still_in_the_keeper_duel_loses_the_ball():
    # The keeper (chase) runs out and kicks the ball: the episode ends, no success.
    env = sos_soccer_env.SoccerTeamEnv(scenario="1v1-keeper")
    env.reset(seed=3)
    for _ in range(100):
        _, _, terminated, _, info = env.step(np.zeros((1, 4), np.float32))
        if terminated:
            break
    assert terminated and info["success"] == 0 and info["cycles"] < 100
    assert env._batch.early_end(0) == "lost"
    with pytest.raises(ValueError, match=r"game is over \(ended early: lost\)"):
        env.step(np.zeros((1, 4), np.float32))


def test_vector_envs_autoreset_after_an_early_end_and_report_success():
    venv = sos_soccer_env.vector_env(3, scenario="penalty-empty-goal")
    assert venv.possible_agents == ["home_0", "away_0"]
    chase = sos_soccer_env.make_bot("chase")
    obs, _ = venv.reset(seed=10)
    ended = np.zeros(3, bool)
    for _ in range(50):
        actions = np.zeros((3, 2, 4), np.float32)
        actions[:, 0] = chase.act(obs[:, 0])
        obs, _, term, _, infos = venv.step(actions)
        if term.any():
            assert (infos["game"]["success"][term] == 1).all()
            assert (infos["game"]["score"][term] == [1, 0]).all()
            ended |= term
    assert ended.all()
    agents = sos_soccer_env.agent_vector_env(2, scenario="3v1-keeper")
    assert agents.num_envs == 2 * 5 and agents.agent_names[3] == "away_0"
    obs, _ = agents.reset(seed=0)
    assert obs.shape == (10, 13)


def test_same_seed_same_scenario_game():
    def play(seed):
        env = sos_soccer_env.parallel_env(scenario="counterattack", noise=True)
        rng = np.random.default_rng(0)
        env.reset(seed=seed)
        states = []
        while env.agents:
            env.step({a: rng.uniform(-100, 100, 4) for a in env.agents})
            states.append(env.state())
        return np.array(states)

    a, b = play(7), play(7)
    assert np.array_equal(a, b)
    assert not np.array_equal(play(8)[:1], a[:1])


def test_play_game_plays_a_scenario_with_bots_of_each_size():
    result = sos_soccer_env.envs.parallel.play_game(
        sos_soccer_env.make_bot("chase"),
        sos_soccer_env.make_bot("positional"),
        seed=3,
        scenario="3v1-keeper",
    )
    assert result["cycles"] <= 150


@pytest.mark.parametrize("name", NAMES)
def test_pettingzoo_and_gymnasium_checks_pass(name):
    short = {"max_cycles": 40} if name in ("5v5-half", "full-game") else {}
    parallel_api_test(sos_soccer_env.parallel_env(scenario=name, **short), num_cycles=60)
    api_test(sos_soccer_env.env(scenario=name, **short), num_cycles=30)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(sos_soccer_env.SoccerTeamEnv(scenario=name, **short), skip_render_check=True)


def test_a_scenario_renders_and_replays_with_unequal_teams(tmp_path):
    from sos_soccer_env.media import replay as media_replay

    env = sos_soccer_env.parallel_env(scenario="3v1-keeper", render_mode="rgb_array")
    env.reset(seed=1)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3
    path = tmp_path / "academy.json"
    media_replay.record_game(
        path, sos_soccer_env.make_bot("chase"), sos_soccer_env.make_bot("positional"),
        seed=1, scenario="3v1-keeper",
    )  # fmt: skip
    replay = media_replay.load(path)
    assert replay.players.shape[1] == 5
    html = tmp_path / "academy.html"
    media_replay.write_html(path, html)
    assert '"away_players_per_team":2' in html.read_text()


def test_shared_team_vec_env_plays_the_learner_side_of_an_unequal_scenario():
    pytest.importorskip("stable_baselines3")
    from sos_soccer_env.rl.sb3 import SharedTeamVecEnv

    env = SharedTeamVecEnv(2, opponent="positional", scenario="3v1-keeper", seed=0)
    assert env.num_envs == 2 * 3 and env.opponent_players == 2
    assert env.state_size == 5 * 6 + 5
    obs = env.reset()
    assert obs.shape == (6, 13) and env.states().shape == (2, 35)
    with pytest.raises(ValueError, match="'both' needs teams of one size.*3 v 2"):
        SharedTeamVecEnv(2, learner_side="both", scenario="3v1-keeper")
    # Standing still, the keeper's team wins the ball: an early end, never a truncation.
    stand = np.zeros((6, 4), np.float32)
    for _ in range(150):
        obs, rewards, dones, infos = env.step(stand)
        if dones.any():
            break
    assert dones.any() and env.early_ended[dones.reshape(2, 3)[:, 0]].all()
    done = int(np.flatnonzero(dones)[0])
    assert infos[done]["TimeLimit.truncated"] is False
    assert infos[done - done % 3]["game"]["cycles"] < 150


def test_an_early_end_is_a_termination_in_mappo_s_targets_under_either_whistle():
    pytest.importorskip("torchrl")
    from sos_soccer_env.rl.mappo import transition

    m, n = 2, 3
    obs, states = np.zeros((m, n, 13), np.float32), np.zeros((m, 35), np.float32)
    dones = np.array([[True] * n, [True] * n])
    early = np.array([True, False])  # match 0 by a goal, match 1 at the whistle
    td = transition(obs, np.zeros((m, n), np.float32), dones, states, "truncation", early)
    terminated = td["players", "terminated"][:, 0, 0].tolist()
    truncated = td["players", "truncated"][:, 0, 0].tolist()
    assert terminated == [True, False] and truncated == [False, True]


def test_sos_baselines_trains_on_a_scenario(tmp_path):
    pytest.importorskip("torchrl")
    from sos_soccer_env.rl import baselines

    algo = "mappo"  # IPPO shares the env, the options and the evaluation
    code = baselines.main(
        ["train", "--algo", algo, "--scenario", "1v1-keeper", "--timesteps", "200",
         "--seed", "1", "--out", str(tmp_path), "--num-matches", "2", "--n-steps", "50",
         "--batch-size", "50", "--n-epochs", "1", "--eval-every", "100000",
         "--eval-seeds", "2", "--no-progress"]
    )  # fmt: skip
    assert code == 0
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["scenario"] == "1v1-keeper" and run["learner_side"] == "home"
    assert run["last_eval"][0]["opponent"] == "chase"
    assert run["last_eval"][0]["games"] == 2  # the learner's side only
    assert 0.0 <= run["last_eval"][0]["success_rate"] <= 1.0
    assert baselines.main(["train", "--scenario", "nope", "--out", str(tmp_path / "x")]) == 2


def test_the_scenario_parts_are_options_of_every_env_too():
    # Unequal teams from the formation, without a scenario: 2 v 3, each side's spaces.
    env = sos_soccer_env.parallel_env(players_per_team=2, away_players_per_team=3)
    assert env.possible_agents == ["home_0", "home_1", "away_0", "away_1", "away_2"]
    obs, _ = env.reset(seed=0)
    assert set(obs) == set(env.possible_agents)
    assert "success" not in env._infos(env.agents)["home_0"]
    team = sos_soccer_env.SoccerTeamEnv(team="away", players_per_team=2, away_players_per_team=3)
    assert team.observation_space.shape == (3, 13)
    with pytest.raises(ValueError, match=r"unknown episode setting\(s\) \['end_on_gaol'\]"):
        sos_soccer_env.parallel_env(episode={"end_on_gaol": True})
    with pytest.raises(ValueError, match=r"away_players_per_team` = 31: expected an integer in"):
        sos_soccer_env.parallel_env(away_players_per_team=31)
    with pytest.raises(ValueError, match=r"start.ball` = \(0, 40\): expected a point"):
        sos_soccer_env.parallel_env(
            players_per_team=1, start={"home": [[0, 0]], "away": [[5, 5]], "ball": [0, 40]}
        )


def test_the_picklable_env_of_a_scenario_copies_as_that_scenario():
    pytest.importorskip("stable_baselines3")
    import pickle

    from sos_soccer_env.rl.sb3 import picklable_parallel_env

    env = picklable_parallel_env(scenario="3v1-keeper")
    twin = pickle.loads(pickle.dumps(env))
    assert twin.possible_agents == env.possible_agents and twin.scenario == "3v1-keeper"
    assert twin.config == env.config
    _, infos = twin.reset(seed=0)
    assert infos["away_1"]["success"] == 0

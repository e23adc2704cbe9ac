"""MAPPO: PPO with a centralized critic on the game's state (TorchRL; ``rl`` extra).

The learner's players share one actor (each player's 13 inputs to the means
of its 4 outputs, a tanh-squashed Gaussian with one learned spread per output,
sampled in the rollout), as in IPPO; the critic is centralized: each player's
value from the whole game state (``SharedTeamVecEnv.states``: every player's
and the ball's position and velocity, seen from the learner's side) and its
index (``--critic player``, an agent-specific critic as Yu et al. 2022, "The
Surprising Effectiveness of PPO in Cooperative Multi-Agent Games", advise),
since each player's reward has its own approach shaping; ``--critic team`` is the
earlier critic, one value of the team for all its players, which can fit only their
mean return. With ``--whistle
truncation`` (the default) the final whistle is a time limit: GAE bootstraps the
value of the whistle's state and observations (``final_states``,
``final_observations``), and the critic does not see the clock, like the
clock-blind actor it serves; ``--whistle termination`` is the earlier target (no
value after the whistle, the clock in the state). The PPO pieces are TorchRL's
(``ClipPPOLoss``, ``GAE``, ``ProbabilisticActor``, ``TanhNormal``), used as in TorchRL's
``examples/multiagent/mappo_ippo.py``; the rollout is a plain loop over
``SharedTeamVecEnv`` (one Rust batch, the opponents in one call a step), so
both baselines play exactly the same games.

A model is saved as a torch state dict with its shape (``best_model.pt``,
``model.pt``; loaded with ``weights_only=True``: no code runs on load) and
plays as a team through ``teams.policies.MAPPOTeam`` (``load_policy("mappo:PATH")``).
"""

from __future__ import annotations

import copy
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from sos_soccer_env._core import ACTION_SIZE
from sos_soccer_env.rl import files, resume
from sos_soccer_env.rl.learning_rate import LearningRate
from sos_soccer_env.teams.policies import MAPPOTeam, mappo_actor_network

#: TorchRL warns that the advantage has more dimensions than the batch (the players):
#: normalizing it over all of them, players included, is this MAPPO's choice (its
#: results in docs/rl-baselines.md), so the warning leaves a user nothing to do.
ADVANTAGE_WARNING = "You requested advantage normalization"

try:
    import torch
    from torch import nn
except ImportError as err:  # pragma: no cover - exercised without the extra
    raise ImportError(
        "sos_soccer_env.rl.mappo needs the 'rl' extra (torch, torchrl): "
        "pip install '.[rl]' in the sos-soccer checkout"
    ) from err


#: The critics of ``--critic``: a value per player, or one for the whole team.
CRITICS = ("player", "team")


def critic_network(state_size: int, hidden: int, outputs: int = 1) -> nn.Module:
    """``outputs`` values from ``state_size`` inputs."""
    return nn.Sequential(
        nn.Linear(state_size, hidden),
        nn.Tanh(),
        nn.Linear(hidden, hidden),
        nn.Tanh(),
        nn.Linear(hidden, outputs),
    )


class TeamValue(nn.Module):
    """V(state), one value for the team, the same for each of its ``players``
    (``--critic team``): it can fit only their mean return. ``state_in``: the leading
    entries of a state row it reads (all, or all but the clock)."""

    per_player = False

    def __init__(self, state_in: int, players: int, hidden: int):
        super().__init__()
        self.state_in, self.players = state_in, players
        self.inputs = state_in
        self.net = critic_network(state_in, hidden)

    def forward(self, state, observation):
        value = self.net(state[..., : self.state_in])
        return value.unsqueeze(-2).expand(*value.shape[:-1], self.players, 1)


class PlayerValue(nn.Module):
    """V(state, player): each player's value from the game state and its index
    (``--critic player``): an agent-specific critic, as Yu et al. 2022 advise, so
    players whose rewards differ get their own values. The state (seen from the
    learner's side, its players in their order) holds every player's position and
    heading, so each player's inputs are in it; the index picks one of ``players``
    outputs of the network, which is the one-hot index read by the last layer. So it
    costs what the team's value costs; computed from the player's 13 inputs and one-hot
    index beside the state, once for each of the 11 players, the critic's part of an
    update (GAE's forward and 8 minibatch steps over 128 matches x 32 cycles, one
    thread) took 0.45-0.77 s against 0.06-0.08 s (``benchmarks/bench_critic.py``)."""

    per_player = True

    def __init__(self, state_in: int, players: int, hidden: int):
        super().__init__()
        self.state_in, self.players = state_in, players
        self.inputs = state_in
        self.net = critic_network(state_in, hidden, outputs=players)

    def forward(self, state, observation):
        return self.net(state[..., : self.state_in]).unsqueeze(-1)


def critic_module(kind: str, state_size: int, players: int, hidden: int,
                  whistle: str) -> nn.Module:  # fmt: skip
    """The critic of ``--critic`` (``CRITICS``) for ``--whistle``: with ``truncation``
    it does not read the clock (the state's last entry): the target then treats every
    state alike wherever the game's clock stands, as the actor does."""
    if kind not in CRITICS:
        raise ValueError(f"critic must be one of {CRITICS}, got {kind!r}")
    state_in = state_size - 1 if whistle == "truncation" else state_size
    return (PlayerValue if kind == "player" else TeamValue)(state_in, players, hidden)


def make_loss(policy, value: nn.Module, entropy_coeff: float, gamma: float, lmbda: float):
    """TorchRL's clipped PPO loss with GAE over the rollout's keys: ``value``
    (``critic_module``) reads ``state`` and each player's observation. GAE stops at a
    ``done`` and bootstraps the next value unless ``terminated``: a whistle that is a
    truncation (``transition``) is bootstrapped from the whistle's state."""
    from torchrl.modules import ValueOperator
    from torchrl.objectives import ClipPPOLoss, ValueEstimators

    critic = ValueOperator(
        value, in_keys=["state", ("players", "observation")],
        out_keys=[("players", "state_value")],
    )  # fmt: skip
    loss_module = ClipPPOLoss(
        actor_network=policy,
        critic_network=critic,
        clip_epsilon=0.2,
        entropy_coeff=entropy_coeff,
        normalize_advantage=True,
    )
    loss_module.set_keys(
        reward=("players", "reward"),
        action=("players", "action"),
        sample_log_prob=("players", "action_log_prob"),
        value=("players", "state_value"),
        done=("players", "done"),
        terminated=("players", "terminated"),
        advantage=("players", "advantage"),
        value_target=("players", "value_target"),
    )
    loss_module.make_value_estimator(ValueEstimators.GAE, gamma=gamma, lmbda=lmbda)
    return loss_module


def advantages(loss_module, data) -> None:
    """GAE over a rollout ``data`` ([matches, time]): writes each player's
    ``advantage`` and ``value_target`` into it, with the loss's current critic."""
    with torch.no_grad():
        loss_module.value_estimator(
            data,
            params=loss_module.critic_network_params,
            target_params=loss_module.target_critic_network_params,
        )


def transition(observations: np.ndarray, rewards: np.ndarray, dones: np.ndarray,
               states: np.ndarray, whistle: str, early: np.ndarray | None = None):  # fmt: skip
    """A rollout step's ``next``: the observations (M, n, 13) and states (M, S) at the
    step's end (a finished game's at its whistle: ``final_observations``,
    ``final_states``), rewards and dones (M, n). A whistle is ``done``; ``terminated``
    too only with ``whistle="termination"``, else it is ``truncated``; a game a
    scenario's rule ended early (``early``, (M,) bool) is always ``terminated``."""
    from tensordict import TensorDict

    m, n = dones.shape
    done = torch.from_numpy(np.ascontiguousarray(dones).reshape(m, n, 1))
    terminated = done.clone() if whistle == "termination" else torch.zeros_like(done)
    if early is not None and early.any():
        terminated |= torch.from_numpy(np.repeat(early, n).reshape(m, n, 1)) & done
    return TensorDict(
        {"players": {"observation": torch.from_numpy(observations),
                     "reward": torch.from_numpy(rewards.reshape(m, n, 1)),
                     "done": done, "terminated": terminated, "truncated": done & ~terminated},
         "state": torch.from_numpy(states)},
        batch_size=[m],
    )  # fmt: skip


def save_model(actor: nn.Module, hidden: int, path: Path) -> None:
    """The actor as ``MAPPOTeam.load`` reads it, written atomically (``rl/files.py``)."""
    files.write_atomic(path, model_writer(actor, hidden))


def model_writer(actor: nn.Module, hidden: int):
    """A ``write(file)`` of the actor (its state when the write runs)."""
    return lambda f: torch.save({"hidden": hidden, "actor": actor.state_dict()}, f)


def action_scale(log_std_init: float) -> nn.Module:
    """The actions' Gaussian spread: one learned log standard deviation per
    output, the same in every state (tensordict's ``AddStateIndependentNormalScale``),
    as IPPO's SB3 policy has and the MAPPO paper's code. A spread computed from
    the state (TorchRL's multi-agent example) shrank from e^-1 to 0.10-0.12 in
    23 million player-steps and 0.02-0.03 by 185 million, with a median 27% of
    an update's last minibatch clipped from 20 million on (IPPO's spread: 0.29
    at 26 million, 1-3% clipped)."""
    from tensordict.nn import AddStateIndependentNormalScale

    return AddStateIndependentNormalScale(ACTION_SIZE, scale_mapping="exp",
                                          init_value=float(log_std_init))  # fmt: skip


def sampling_policy(actor_net: nn.Module, scale: nn.Module):
    """The rollout's stochastic policy: the means of ``actor_net`` and the spread
    of ``scale`` (``action_scale``), a tanh-squashed Gaussian (TorchRL's
    ``ProbabilisticActor``), writing each player's ``("players", "action")`` and
    its log-probability.

    It samples (``InteractionType.RANDOM``). TorchRL's default is the
    deterministic action, and only its collectors switch to sampling; this
    rollout is a plain loop, and with the default every action was the mean,
    so PPO saw no exploration and MAPPO learned nothing (no goal in 44 288
    training games against ``still``, its reward falling)."""
    from tensordict.nn import InteractionType, TensorDictModule
    from torchrl.modules import ProbabilisticActor, TanhNormal

    return ProbabilisticActor(
        module=TensorDictModule(
            nn.Sequential(actor_net, scale),
            in_keys=[("players", "observation")],
            out_keys=[("players", "loc"), ("players", "scale")],
        ),
        in_keys={"loc": ("players", "loc"), "scale": ("players", "scale")},
        out_keys=[("players", "action")],
        distribution_class=TanhNormal,
        distribution_kwargs={"low": -1.0, "high": 1.0},
        return_log_prob=True,
        log_prob_key=("players", "action_log_prob"),
        default_interaction_type=InteractionType.RANDOM,
    )


def load_resumable(path: Path) -> dict:
    """A sitting's saved actor, critic, spread and optimizer (``resume-*.pt``); one
    written by the earlier MAPPO, whose spread came from the state, is refused."""
    saved = torch.load(path, weights_only=True)
    if "scale" not in saved:
        raise ValueError(
            f"{path} was written by an earlier MAPPO (an actor with its spread computed "
            "from the state, commit a14f8c9 or before); resume it with that version, or "
            "start a new run"
        )
    return saved


def carried_optimizer(loss_module, previous: torch.optim.Optimizer) -> torch.optim.Adam:
    """Adam over the loss's parameters at ``previous``'s settings, each parameter that
    ``previous`` also steps keeping its moments (the actor's and its spread's across a
    curriculum's stage change; a fresh critic starts without, as at a run's start)."""
    optim = torch.optim.Adam(loss_module.parameters(), previous.param_groups[0]["lr"])
    for parameter in loss_module.parameters():
        if parameter in previous.state:
            optim.state[parameter] = previous.state[parameter]
    return optim


def train_mappo(args, out: Path, options: dict, schedule, evaluator, restored,
                curriculum=None) -> dict[str, Any]:  # fmt: skip
    """MAPPO's run; ``restored`` is the resumed run's ``resume.load_state`` with its
    ``load_resumable`` as ``"mappo_state"`` (or None), ``curriculum`` the run's
    ``rl.curriculum.Curriculum`` (or None)."""
    from tensordict import TensorDict
    from torch.utils.tensorboard import SummaryWriter

    from sos_soccer_env.rl.curriculum import after_evaluation, game_env, next_game_env
    from sos_soccer_env.rl.evaluation import timings_summary

    saved = None if restored is None else restored["mappo_state"]
    # A resumed run draws its games afresh: new seeds from where it stopped.
    first_step = 0 if restored is None else restored["timesteps"]
    torch.manual_seed(args.seed + first_step)
    env = game_env(args, options, schedule, curriculum, first_step)
    m, n = env.num_matches, env.players_per_team
    actor_net = mappo_actor_network(args.hidden)
    scale = action_scale(args.log_std_init)
    policy = sampling_policy(actor_net, scale)

    start = time.perf_counter()  # the warm start counts against the time budget
    team_value = critic_module(args.critic, env.state_size, n, args.hidden, args.whistle)
    warm_start = None
    if args.warm_start:
        from sos_soccer_env.rl import imitation

        demos = imitation.demonstrations(args, options, schedule)
        warm_start = imitation.record(args, demos)
        warm_start |= imitation.clone_into_mappo(actor_net, team_value, demos,
                                                 args.warm_start_epochs, args.seed)  # fmt: skip
        save_model(actor_net, args.hidden, out / "warm_start.pt")  # the clone itself
        anchor = imitation.Anchor(
            imitation.mappo_actor_loss(actor_net, demos), actor_net.parameters(),
            len(demos.observations), until=args.warm_start_anchor,
            steps_per_update=args.warm_start_anchor_steps, seed=args.seed,
        )  # fmt: skip
    loss_module = make_loss(policy, team_value, args.ent_coef, args.gamma, args.gae_lambda)
    optim = torch.optim.Adam(loss_module.parameters(), args.learning_rate)
    learning_rate = LearningRate(args.learning_rate, args.lr_schedule, args.timesteps,
                                 args.time_budget)  # fmt: skip
    writer = SummaryWriter(str(out / "tb" / "mappo"))

    def learner_team() -> MAPPOTeam:
        return MAPPOTeam(copy.deepcopy(actor_net).eval(), normalize=False)

    def add_snapshot(name: str) -> None:
        """A frozen copy of the actor joins the pool, and pool/ (for a resume)."""
        frozen = copy.deepcopy(actor_net).eval()
        schedule.add_snapshot(name, MAPPOTeam(frozen, normalize=True, name=name))
        (out / "pool").mkdir(parents=True, exist_ok=True)
        save_model(frozen, args.hidden, resume.snapshot_file(out, name, ".pt"))

    steps = 0
    next_eval = 0
    next_snapshot = args.snapshot_every
    timings = {"rollout_s": 0.0, "update_s": 0.0, "skipped_minibatches": 0}
    if restored is not None:
        actor_net.load_state_dict(saved["actor"])
        team_value.load_state_dict(saved["critic"])
        scale.load_state_dict(saved["scale"])
        optim.load_state_dict(saved["optim"])
        steps, next_eval = restored["timesteps"], restored["next_eval"]
        next_snapshot = restored["next_snapshot"]
        timings.update(restored["timings"])
        env.games_played, env.step_seconds = restored["games_played"], restored["env_step_s"]
        # The clock goes on from the sittings before (their training and evaluations).
        start -= restored["train_s"] + restored["evaluation_s"]
        resume.restore_schedule(schedule, restored["schedule"], out, MAPPOTeam, ".pt")
    else:
        add_snapshot("self@0")
    obs = env.reset().reshape(m, n, -1)
    state = env.states()

    def evaluate() -> tuple[bool, bool]:
        """The evaluation, and the curriculum's check while it lasts: (the best model so
        far, the check passed its stage); ``commit`` then writes them."""
        learner = learner_team()
        records = evaluator.evaluate(learner, steps, time.perf_counter() - start)
        for name, r in records.items():
            writer.add_scalar(f"eval/{name}/win_rate", r["win_rate"], steps)
            writer.add_scalar(f"eval/{name}/fitness_win_rate", r["fitness_win_rate"], steps)
            writer.add_scalar(f"eval/{name}/goals_for", r["goals_for"], steps)
        score = evaluator.score(records)
        writer.add_scalar("eval/score", score, steps)
        better = score > evaluator.best
        if better:
            evaluator.best = score
        moved_on = False
        if curriculum is not None and curriculum.due(steps):
            check = after_evaluation(curriculum, evaluator, learner, steps)
            writer.add_scalar("curriculum/stage", check["stage"], steps)
            writer.add_scalar("curriculum/success_rate", check["success_rate"], steps)
            moved_on = check["moved_on"]
        return better, moved_on

    def next_game():
        """After a passed stage: the next game's env, critic, loss and optimizer. The actor
        (13 inputs, 4 outputs, shared by the players) carries over whatever the team
        sizes; the critic reads the whole state, 6 inputs a player of both teams, and
        with ``--critic player`` has an output a learner player, so a game of other team
        sizes gets a fresh critic: the old one's weights belong to other players' slots,
        and its values to another game (its length, early ends and opponent), so at most
        a first guess that GAE's targets would overwrite in a few updates, while a fresh
        critic's values are near 0 and its first advantages about the discounted
        returns, noisier but not misleading. Of the same sizes it is kept (as IPPO's,
        which reads a player's 13 inputs, always is). Adam keeps the actor's moments."""
        new_env = next_game_env(args, options, schedule, curriculum, steps, env)
        critic = team_value
        if (new_env.state_size, new_env.players_per_team) != (env.state_size, n):
            critic = critic_module(args.critic, new_env.state_size, new_env.players_per_team,
                                   args.hidden, args.whistle)  # fmt: skip
        loss = make_loss(policy, critic, args.ent_coef, args.gamma, args.gae_lambda)
        return new_env, critic, loss, carried_optimizer(loss, optim)

    def commit(better: bool) -> None:
        """The evaluation's models and the run's state (``rl/resume.py``): after a stage
        change, of the next game, so a resume goes on with its critic."""

        def write(f) -> None:
            state = {"actor": actor_net.state_dict(), "critic": team_value.state_dict(),
                     "scale": scale.state_dict(), "optim": optim.state_dict()}  # fmt: skip
            torch.save(state, f)

        # This evaluation's records are in curves.jsonl; its models, then the commit.
        resume.save_state(
            out, steps, write, ".pt",
            best_model=model_writer(actor_net, args.hidden) if better else None,
            train_s=evaluator.training_seconds(time.perf_counter() - start),
            evaluation_s=evaluator.seconds, best=evaluator.best,
            schedule=resume.schedule_state(schedule), next_eval=next_eval,
            next_snapshot=next_snapshot, games_played=env.games_played,
            env_step_s=env.step_seconds, timings=timings,
            curriculum=None if curriculum is None else curriculum.state(),
        )  # fmt: skip

    while steps < args.timesteps:
        trained_s = evaluator.training_seconds(time.perf_counter() - start)
        if args.time_budget and trained_s >= args.time_budget:
            break
        if steps >= next_eval:
            next_eval += args.eval_every
            better, moved_on = evaluate()
            if moved_on:
                env, team_value, loss_module, optim = next_game()
                m, n = env.num_matches, env.players_per_team
                obs = env.reset().reshape(m, n, -1)
                state = env.states()
            commit(better)
        # -- rollout: n_steps cycles of every match --------------------------------------
        t = time.perf_counter()
        # The rate of this rollout's update, from the run's progress before it.
        for group in optim.param_groups:
            group["lr"] = learning_rate.at(steps, evaluator.training_seconds(t - start))
        frames = []
        with torch.no_grad():
            for _ in range(args.n_steps):
                td = TensorDict(
                    {"players": {"observation": torch.from_numpy(obs)},
                     "state": torch.from_numpy(state)},
                    batch_size=[m],
                )  # fmt: skip
                policy(td)
                actions = td["players", "action"].numpy().reshape(m * n, -1)
                next_obs, rewards, dones, _ = env.step(actions)
                next_obs = next_obs.reshape(m, n, -1)
                next_state = env.states()
                # The step's end: at a whistle the game's last state, not the kick-off
                # after the autoreset (GAE bootstraps it when the whistle is a truncation).
                end_obs, end_state, early = next_obs, next_state, None
                if dones.any():
                    end_obs = env.final_observations().reshape(m, n, -1)
                    end_state = env.final_states()
                    early = env.early_ended
                td["next"] = transition(end_obs, rewards, dones.reshape(m, n), end_state,
                                        args.whistle, early)  # fmt: skip
                frames.append(td)
                obs, state = next_obs, next_state
        data = torch.stack(frames, dim=1)  # [matches, time]
        steps += m * n * args.n_steps
        timings["rollout_s"] += time.perf_counter() - t
        # -- update: GAE, then epochs of minibatches ------------------------------------
        t = time.perf_counter()
        advantages(loss_module, data)
        flat = data.reshape(-1)
        minibatch = max(1, args.batch_size // n)  # batch_size counts player-steps
        stop = False
        diagnostics = {"kl_approx": [], "clip_fraction": [], "entropy": []}
        for _ in range(args.n_epochs):
            # One gather an epoch, then slices: the same minibatches as gathering each
            # one's rows, with a tenth of the TensorDict indexing.
            shuffled = flat[torch.randperm(flat.shape[0])]
            for batch in shuffled.split(minibatch):
                with warnings.catch_warnings():
                    warnings.filterwarnings("ignore", ADVANTAGE_WARNING, UserWarning)
                    losses = loss_module(batch)
                for key, values in diagnostics.items():
                    values.append(float(losses[key]))
                if args.target_kl is not None and float(losses["kl_approx"]) > 1.5 * args.target_kl:
                    stop = True  # SB3's rule: the update has moved the policy far enough
                    break
                loss = losses["loss_objective"] + losses["loss_critic"] + losses["loss_entropy"]
                if not torch.isfinite(loss):
                    # Skip a non-finite step instead of taking it: a warm-started run's
                    # actor turned NaN at 16 M player-steps (the likely cause: an action
                    # that tanh rounds onto a bound has log-probability -inf).
                    timings["skipped_minibatches"] += 1
                    continue
                optim.zero_grad()
                loss.backward()
                if not torch.isfinite(nn.utils.clip_grad_norm_(loss_module.parameters(), 0.5)):
                    timings["skipped_minibatches"] += 1  # the same, found in the gradient
                    continue
                optim.step()
            if stop:
                break
        if warm_start is not None:
            anchor.after_update(steps)
        timings["update_s"] += time.perf_counter() - t
        writer.add_scalar("train/loss_objective", float(losses["loss_objective"].detach()), steps)
        writer.add_scalar("train/loss_critic", float(losses["loss_critic"].detach()), steps)
        # SB3's diagnostics of an update, as it logs them: means over its minibatches.
        writer.add_scalar("train/approx_kl", float(np.mean(diagnostics["kl_approx"])), steps)
        writer.add_scalar("train/clip_fraction", float(np.mean(diagnostics["clip_fraction"])),
                          steps)  # fmt: skip
        writer.add_scalar("train/learning_rate", optim.param_groups[0]["lr"], steps)
        writer.add_scalar("train/entropy", float(np.mean(diagnostics["entropy"])), steps)
        # The Gaussian's spread before the tanh: the entropy also falls as means near a bound.
        writer.add_scalar("train/std", float(data["players", "scale"].mean()), steps)
        writer.add_scalar("train/reward_per_step", float(data["next", "players", "reward"].mean()),
                          steps)  # fmt: skip
        writer.add_scalar("schedule/stage", schedule.stage, steps)
        if steps >= next_snapshot:
            next_snapshot += args.snapshot_every
            add_snapshot(f"self@{steps}")
    training = timings["rollout_s"] + timings["update_s"]
    if warm_start is not None:
        warm_start |= {"anchor_until": args.warm_start_anchor, "anchor_steps": anchor.steps_done}
    better, moved_on = evaluate()
    if moved_on:  # passed with no budget left: a resume goes on with the next game
        env, team_value, loss_module, optim = next_game()
    commit(better)
    wall = time.perf_counter() - start
    save_model(actor_net, args.hidden, out / "model.pt")
    writer.close()
    return {
        "algorithm": "MAPPO: PPO (TorchRL ClipPPOLoss, GAE), shared actor, critic on the state"
        + (", a value per player" if args.critic == "player" else ", the team's value"),
        "timesteps": int(steps),
        "games": env.games_played,
        "wall_s": round(wall, 1),
        "timings_s": timings_summary(
            env_step=env.step_seconds,
            rollout=timings["rollout_s"],
            training=training,
            evaluation=evaluator.seconds,
            timesteps=steps,
        ),
        "mappo": {
            "n_steps": args.n_steps, "batch_size": args.batch_size, "n_epochs": args.n_epochs,
            "learning_rate": args.learning_rate, "lr_schedule": args.lr_schedule,
            "gamma": args.gamma,
            "gae_lambda": args.gae_lambda, "ent_coef": args.ent_coef, "hidden": args.hidden,
            "clip_epsilon": 0.2, "max_grad_norm": 0.5, "state_size": env.state_size,
            "log_std_init": args.log_std_init, "target_kl": args.target_kl,
            "critic": args.critic, "whistle": args.whistle,
            "critic_inputs": team_value.inputs, "critic_outputs": team_value.net[-1].out_features,
            "skipped_minibatches": timings["skipped_minibatches"],
        },  # fmt: skip
        "model": str(out / "model.pt"),
        "best_model": str(out / "best_model.pt"),
        "warm_start": warm_start,
    }

"""``sos-league``: a round robin among any mix of teams, with ratings and confidence intervals.

::

    sos-league still chase random evo300=evolved:runs/evo/champion.json \\
        ppo=ppo:runs/ppo/model.zip --seeds 10 --out runs/league

Every pairing plays on both sides over the same K seeds (``--first-seed`` ..
``+ K - 1``), so each pair meets 2K times. The seeds matter through the
rcssserver movement noise and a 1 m start jitter (``--no-noise`` and
``--start-jitter`` change that), and they seed the random bot. Games play in
batches of matches stepped together in Rust (``_core.Batch``), the teams'
actions computed per batch (``PolicyBatch``), the same games as ``play_game``.

The table: games, won, drawn, lost, goals for and against, mean fitness (the
paper's, per game), points share (a win 1, a draw 1/2). A game is won by the
higher fitness, the paper's rule (``--win-by goals``: by the score; most games
between weak teams end 0-0), and a Bradley-Terry rating on
the Elo scale (400 log10 of the strength, mean 0) fitted by Hunter's MM
algorithm with draws as half a win each and a prior of one drawn game per
pairing (so an unbeaten team stays finite), with a 95% bootstrap interval
(games resampled within each pairing). Written as ``league.md``,
``league.json`` and ``league.png`` in ``--out``.

A rating puts teams on one line, but a league of evolved teams can have
cycles (A beats B beats C beats A). ``--alpha-rank`` adds the non-transitive
view: the payoff matrix (points share of each team against each other) and
each team's alpha-rank mass (Omidshafiei et al. 2019, single population):
the stationary distribution of a Markov chain in which a population of
``ALPHA_RANK_POPULATION`` plays one team and a mutant playing another takes
over with the Fermi fixation probability of their payoff difference, at
selection intensity ``--alpha`` (default 100, large enough that a 0.55
points share already decides a pairing). Mass goes to the teams no other
team beats, shared equally inside a cycle (rock-paper-scissors: a third each).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from itertools import combinations
from pathlib import Path
from typing import Any

import numpy as np

from sos_soccer_env import _core, console
from sos_soccer_env.envs import spaces as soccer_spaces
from sos_soccer_env.envs.config import build_config, build_env_config, team_sizes
from sos_soccer_env.teams.policies import PolicyBatch, load_policy
from sos_soccer_env.teams.threads import INFERENCE_THREADS, check_threads, torch_threads

#: Match options of the league: noise and jitter make the seeds matter.
LEAGUE_OPTIONS: dict[str, Any] = {"noise": True, "start_jitter": 1.0}


def parse_participant(text: str) -> tuple[str, str]:
    """``NAME=SPEC`` or a bare ``SPEC`` (named after the spec: a bot's name, or the
    file's folder and stem for ``evolved:`` and ``ppo:``)."""
    if "=" in text:
        name, spec = text.split("=", 1)
        if not name:
            raise ValueError(f"participant {text!r} has an empty name before '='")
        return name, spec
    for prefix in ("evolved:", "ppo:", "mappo:"):
        if text.startswith(prefix):
            path = Path(text[len(prefix) :])
            return f"{prefix[:-1]}:{path.parent.name}/{path.stem}", text
    return text, text


def load_team(spec: str, **options) -> Any:
    """``load_policy(spec)``; a file that cannot be read is a ``ValueError`` naming the
    team's spec and the file."""
    try:
        return load_policy(spec, **options)
    except OSError as err:
        where = f"cannot read {err.filename}: {err.strerror}" if err.filename else str(err)
        raise ValueError(f"team {spec!r}: {where}") from None


def require_models(specs) -> None:
    """A ``ValueError`` with the install command when a ``ppo:`` or ``mappo:`` team's
    packages (the 'rl' extra) are missing."""
    kinds = {spec.split(":", 1)[0] for spec in specs if spec.startswith(("ppo:", "mappo:"))}
    needed = {"torch": "torch"} if kinds else {}
    if "ppo" in kinds:
        needed["stable_baselines3"] = "stable-baselines3"
    missing = console.missing_modules(needed)
    if missing:
        teams = " and ".join(f"{kind}:" for kind in sorted(kinds))
        raise ValueError(f"{teams} teams need {', '.join(missing)} of the 'rl' extra, not "
                         f"installed here: {console.install_hint('rl')}")  # fmt: skip


def play_games(
    games: list[tuple[Any, Any, int]], batch_size: int = 256, details: bool = False,
    threads: int | None = INFERENCE_THREADS, **options,
) -> list[dict]:  # fmt: skip
    """Plays (home policy, away policy, seed) games, ``batch_size`` at a time in one Rust
    batch; returns one result per game (score, fitness, cycles) in order. The same games
    as ``play_game(home, away, seed, **options)``. ``details``: each result also has the
    guideline ``counts`` of both teams and ``outside_share``, each team's share of
    player-cycles spent outside the field lines (the players may go ``player_margin``
    beyond them). ``threads``: torch's threads while the games play (``teams.threads``:
    one by default; None leaves the caller's count), the caller's count again after."""
    with torch_threads(threads):
        return _play_games(games, batch_size, details, **options)


def _play_games(games, batch_size: int, details: bool, **options) -> list[dict]:
    config = build_env_config(**options) if "scenario" in options else build_config(**options)
    n, away = team_sizes(config)
    players = n + away
    # A scenario's episode rules end games at different cycles: the batch then
    # autoresets each finished match and its first game's result is kept.
    early = bool(config.get("episode"))
    half_length, half_width = config["field"]["length"] / 2, config["field"]["width"] / 2
    state = np.zeros(players * 5 + 4, np.float32)
    results: list[dict] = []
    for start in range(0, len(games), batch_size):
        chunk = games[start : start + batch_size]
        m = len(chunk)
        seeds = [int(seed) & 0xFFFF_FFFF_FFFF_FFFF for _, _, seed in chunk]
        batch = _core.Batch(json.dumps(config), seeds)
        home, away_team = PolicyBatch(m), PolicyBatch(m)
        for i, (h, a, seed) in enumerate(chunk):
            # The same policy seeds as play_game (the one Rust loop).
            home_seed, away_seed = _core.policy_seeds(int(seed) & 0xFFFF_FFFF_FFFF_FFFF)
            home.assign(i, h, seed=home_seed)
            away_team.assign(i, a, seed=away_seed)
        obs = np.zeros((m, players, soccer_spaces.OBS_SIZE), np.float32)
        rewards = np.zeros((m, players), np.float32)
        over = np.zeros(m, bool)
        ended = np.zeros(m, bool)
        reset = np.zeros(m, bool)
        final_obs = np.zeros_like(obs)
        finished: list[dict | None] = [None] * m
        actions = np.zeros((m, players, 4), np.float32)
        outside = np.zeros((m, 2))  # player-cycles outside the lines, per team
        batch.observations_into(obs)
        while not over.all():
            live = np.flatnonzero(~over)
            actions[:, :n] = home.act(obs[:, :n])
            actions[:, n:] = away_team.act(obs[:, n:])
            if early:
                batch.step_autoreset(actions, "next_step", obs, rewards, ended, reset, final_obs)
                for i in np.flatnonzero(ended & ~over):
                    finished[i] = json.loads(batch.last_result_json(int(i)))
            else:
                batch.step(actions, obs, rewards, ended)
            if details:
                for i in live:
                    # (next_step: a match that just ended keeps its last state until the
                    # next call resets it)
                    batch.state_into(int(i), state)
                    xy = state[: players * 5].reshape(players, 5)[:, :2]
                    out = (np.abs(xy[:, 0]) > half_length) | (np.abs(xy[:, 1]) > half_width)
                    outside[i] += out[:n].sum(), out[n:].sum()
            over |= ended
        for i in range(m):
            r = finished[i] or json.loads(batch.result_json(i))
            result = {"score": r["score"], "fitness": r["fitness"], "cycles": r["cycles"]}
            if details:
                result["counts"] = r["counts"]
                cycles = max(1, r["cycles"])
                result["outside_share"] = (outside[i] / [cycles * n, cycles * away]).tolist()
            results.append(result)
    return results


def bradley_terry(wins: np.ndarray, prior: float = 1.0, iters: int = 500) -> np.ndarray:
    """Bradley-Terry strengths by Hunter's MM algorithm; ``wins[i, j]``: i's wins over j
    (draws counted half to each). ``prior`` drawn games are added to every pairing.
    Returns log-strengths with mean 0."""
    k = wins.shape[0]
    w = wins + prior / 2.0 * (1.0 - np.eye(k))
    games = w + w.T
    total = w.sum(axis=1)
    p = np.ones(k)
    for _ in range(iters):
        denom = (games / (p[:, None] + p[None, :])).sum(axis=1)
        new = total / denom
        new /= np.exp(np.log(new).mean())
        if np.max(np.abs(new - p)) < 1e-10:
            p = new
            break
        p = new
    return np.log(p)


def _win_matrix(k: int, records: list[tuple[int, int, float]]) -> np.ndarray:
    w = np.zeros((k, k))
    for i, j, s in records:  # s: i's points (1 win, 0.5 draw, 0 loss)
        w[i, j] += s
        w[j, i] += 1.0 - s
    return w


ELO = 400.0 / np.log(10.0)


def ratings(
    k: int, records: list[tuple[int, int, float]], bootstrap: int = 1000, seed: int = 0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Elo-scale Bradley-Terry ratings and a 95% percentile bootstrap interval, games
    resampled with replacement within each pairing."""
    point = bradley_terry(_win_matrix(k, records)) * ELO
    by_pair: dict[tuple[int, int], list[float]] = {}
    for i, j, s in records:
        by_pair.setdefault((i, j), []).append(s)
    rng = np.random.default_rng(seed)
    samples = np.empty((bootstrap, k))
    pairs = [(i, j, np.array(v)) for (i, j), v in by_pair.items()]
    for b in range(bootstrap):
        w = np.zeros((k, k))
        for i, j, s in pairs:
            won = rng.choice(s, size=len(s), replace=True).sum()
            w[i, j] += won
            w[j, i] += len(s) - won
        samples[b] = bradley_terry(w) * ELO
    if bootstrap:
        lo, hi = np.percentile(samples, [2.5, 97.5], axis=0)
    else:
        lo, hi = point.copy(), point.copy()
    return point, lo, hi


def payoff_matrix(k: int, records: list[tuple[int, int, float]]) -> np.ndarray:
    """Points share of row i against column j (0.5 on the diagonal and where they never met)."""
    won = _win_matrix(k, records)
    games = won + won.T
    share = np.full((k, k), 0.5)
    met = games > 0
    share[met] = won[met] / games[met]
    return share


#: The population size m of alpha-rank's evolutionary model.
ALPHA_RANK_POPULATION = 50


def _fixation(gain: np.ndarray, alpha: float, m: int) -> np.ndarray:
    """Probability that one mutant with payoff advantage ``gain`` takes over a population
    of m: (1 - e^(-a g)) / (1 - e^(-m a g)), 1/m when g = 0, computed without overflow."""
    x = alpha * np.asarray(gain, dtype=float)
    out = np.full(x.shape, 1.0 / m)
    up, down = x > 0, x < 0
    out[up] = -np.expm1(-x[up]) / -np.expm1(-m * x[up])
    y = -x[down]  # a disadvantage: e^(-(m-1) y) (1 - e^-y) / (1 - e^(-m y))
    out[down] = np.exp(-(m - 1) * y) * -np.expm1(-y) / -np.expm1(-m * y)
    return out


def alpha_rank(
    payoff: np.ndarray, alpha: float = 100.0, population: int = ALPHA_RANK_POPULATION
) -> np.ndarray:
    """Alpha-rank masses of the strategies of a symmetric game; ``payoff[i, j]``: i's payoff
    against j. The stationary distribution of the chain that moves from i to j with
    probability fixation(payoff[j, i] - payoff[i, j]) / (k - 1)."""
    payoff = np.asarray(payoff, dtype=float)
    k = payoff.shape[0]
    if payoff.shape != (k, k) or k < 1:
        raise ValueError(f"alpha_rank needs a square payoff matrix, got shape {payoff.shape}")
    if not alpha > 0:
        raise ValueError(f"alpha must be > 0, got {alpha}")
    if k == 1:
        return np.ones(1)
    chain = _fixation(payoff.T - payoff, alpha, population) / (k - 1)
    np.fill_diagonal(chain, 0.0)
    np.fill_diagonal(chain, 1.0 - chain.sum(axis=1))
    # pi (P - I) = 0 with sum(pi) = 1: the sink component of a league is unique, so is pi.
    system = np.vstack([(chain - np.eye(k)).T, np.ones(k)])
    target = np.zeros(k + 1)
    target[-1] = 1.0
    pi = np.linalg.lstsq(system, target, rcond=None)[0]
    pi = np.clip(pi, 0.0, None)
    return pi / pi.sum()


WIN_BY = ("fitness", "goals")


def _points(result: dict, win_by: str) -> float:
    """The home team's points of a game: 1 win, 0.5 draw, 0 loss."""
    key = "fitness" if win_by == "fitness" else "score"
    h, a = result[key]
    return 1.0 if h > a else 0.0 if h < a else 0.5


def run_league(
    participants: list[tuple[str, str]],
    seeds: int = 10,
    first_seed: int = 0,
    batch_size: int = 256,
    bootstrap: int = 1000,
    win_by: str = "fitness",
    alpha: float | None = None,
    threads: int | None = INFERENCE_THREADS,
    **options,
) -> dict:
    """Plays the round robin; returns the league as plain data (see the module docstring).
    ``alpha``: also the payoff matrix and each team's alpha-rank mass at that intensity.
    ``threads``: torch's threads for the games (``play_games``)."""
    if win_by not in WIN_BY:
        raise ValueError(f"win_by must be one of {WIN_BY}, got {win_by!r}")
    if alpha is not None and not alpha > 0:
        raise ValueError(f"alpha must be > 0, got {alpha}")
    names = [name for name, _ in participants]
    if len(set(names)) != len(names):
        raise ValueError(f"participant names must be unique, got {names}")
    if len(participants) < 2:
        raise ValueError("a league needs at least 2 participants")
    if seeds < 1:
        raise ValueError(f"seeds must be >= 1, got {seeds}")
    options = {**LEAGUE_OPTIONS, **options}
    config = build_config(**options)
    n = config["players_per_team"]
    policies = [load_team(spec, players=n, normalize=config["normalize"])
                for _, spec in participants]  # fmt: skip
    schedule = []
    for i, j in combinations(range(len(participants)), 2):
        for home, away in ((i, j), (j, i)):
            for s in range(seeds):
                schedule.append((home, away, first_seed + s))
    start = time.perf_counter()
    results = play_games(
        [(policies[h], policies[a], seed) for h, a, seed in schedule], batch_size,
        threads=threads, **options,
    )  # fmt: skip
    wall = time.perf_counter() - start
    k = len(participants)
    rows = [
        {"name": name, "spec": spec, "games": 0, "won": 0, "drawn": 0, "lost": 0,
         "by_fitness": [0, 0, 0], "by_goals": [0, 0, 0],
         "goals_for": 0, "goals_against": 0, "fitness_sum": 0.0}
        for name, spec in participants
    ]  # fmt: skip
    # Head to head, both rules: pair (i, j), i < j, seen from i.
    pairs = {
        (i, j): {"team": names[i], "opponent": names[j], "games": 0, "by_fitness": [0, 0, 0],
                 "by_goals": [0, 0, 0], "goals_for": 0, "goals_against": 0}
        for i, j in combinations(range(len(participants)), 2)
    }  # fmt: skip
    games, records = [], []
    for (h, a, seed), r in zip(schedule, results):
        gh, ga = r["score"]
        games.append(
            {"home": names[h], "away": names[a], "seed": seed, "score": r["score"],
             "fitness": r["fitness"]}
        )  # fmt: skip
        fh, fa = r["fitness"]
        pts = _points(r, win_by)
        for me, gf, gag, fit, p in ((h, gh, ga, fh, pts), (a, ga, gh, fa, 1.0 - pts)):
            row = rows[me]
            row["games"] += 1
            row["goals_for"] += gf
            row["goals_against"] += gag
            row["fitness_sum"] += fit
            row["won" if p == 1.0 else "lost" if p == 0.0 else "drawn"] += 1
        for me, other in ((h, a), (a, h)):
            side = 0 if me == h else 1
            by_fitness = _outcome(r["fitness"][side], r["fitness"][1 - side])
            by_goals = _outcome(r["score"][side], r["score"][1 - side])
            rows[me]["by_fitness"][by_fitness] += 1
            rows[me]["by_goals"][by_goals] += 1
            if me < other:
                pair = pairs[(me, other)]
                pair["games"] += 1
                pair["by_fitness"][by_fitness] += 1
                pair["by_goals"][by_goals] += 1
                pair["goals_for"] += r["score"][side]
                pair["goals_against"] += r["score"][1 - side]
        i, j = (h, a) if h < a else (a, h)
        records.append((i, j, pts if h == i else 1.0 - pts))
    point, lo, hi = ratings(k, records, bootstrap=bootstrap)
    payoff = payoff_matrix(k, records)
    if alpha is not None:
        for row, mass in zip(rows, alpha_rank(payoff, alpha)):
            row["alpha_rank"] = float(mass)
    for row, r, lo_, hi_ in zip(rows, point, lo, hi):
        row["mean_fitness"] = row.pop("fitness_sum") / row["games"]
        row["points_share"] = (row["won"] + 0.5 * row["drawn"]) / row["games"]
        row["rating"] = float(r)
        row["rating_low"] = float(lo_)
        row["rating_high"] = float(hi_)
    table = sorted(rows, key=lambda row: -row["rating"])
    extra = {}
    if alpha is not None:
        extra = {
            "alpha_rank": f"alpha-rank mass (single population of {ALPHA_RANK_POPULATION}, "
            f"alpha {alpha:g}) on the points shares",
            "payoff": {"teams": names, "points_share": payoff.round(4).tolist()},
        }
    return {
        "participants": [{"name": n_, "spec": s} for n_, s in participants],
        "seeds": list(range(first_seed, first_seed + seeds)),
        "options": options,
        "win_by": win_by,
        "games_played": len(games),
        "wall_s": round(wall, 2),
        "rating": "Bradley-Terry (MM, draws half a win, prior 1 draw per pairing), Elo scale, "
        f"mean 0; 95% bootstrap interval over {bootstrap} resamples of the games per pairing",
        "table": table,
        "head_to_head": list(pairs.values()),
        **extra,
        "games": games,
    }


def _outcome(mine: float, theirs: float) -> int:
    """0 won, 1 drawn, 2 lost: the index into a W/D/L triple."""
    return 0 if mine > theirs else 2 if mine < theirs else 1


def _wdl(triple) -> str:
    return "-".join(str(x) for x in triple)


def markdown(league: dict) -> str:
    cyclic = "payoff" in league
    # W/D/L by the league's rule, and by the other one beside it.
    other = "goals" if league["win_by"] == "fitness" else "fitness"
    lines = [
        f"| # | team | G | W | D | L | W-D-L by {other} | GF | GA | mean fitness | points "
        "| rating (95% CI) |" + (" alpha-rank |" if cyclic else ""),
        "|---|---|---|---|---|---|---|---|---|---|---|---|" + ("---|" if cyclic else ""),
    ]
    for rank, r in enumerate(league["table"], 1):
        beside = _wdl(r[f"by_{other}"]) if f"by_{other}" in r else "-"
        lines.append(
            f"| {rank} | {r['name']} | {r['games']} | {r['won']} | {r['drawn']} | {r['lost']} "
            f"| {beside} "
            f"| {r['goals_for']} | {r['goals_against']} | {r['mean_fitness']:.4g} "
            f"| {r['points_share']:.3f} "
            f"| {r['rating']:+.0f} [{r['rating_low']:+.0f}, {r['rating_high']:+.0f}] |"
            + (f" {r['alpha_rank']:.3f} |" if cyclic else "")
        )
    seeds = league["seeds"]
    lines += [
        "",
        f"{league['games_played']} games, seeds {seeds[0]}..{seeds[-1]} on both sides of every "
        f"pairing, options {json.dumps(league['options'])}, {league['wall_s']} s. "
        f"W/D/L by {league['win_by']} (a draw: equal {league['win_by']}). "
        f"Rating: {league['rating']}.",
    ]
    if league.get("head_to_head"):
        lines += [
            "",
            "Head to head (the first team's games): W-D-L by fitness (the paper's rule) and "
            "by goals.",
            "",
            "| team | opponent | G | by fitness | by goals | GF | GA |",
            "|---|---|---|---|---|---|---|",
        ]
        for h2h in league["head_to_head"]:
            lines.append(
                f"| {h2h['team']} | {h2h['opponent']} | {h2h['games']} "
                f"| {_wdl(h2h['by_fitness'])} | {_wdl(h2h['by_goals'])} "
                f"| {h2h['goals_for']} | {h2h['goals_against']} |"
            )
    if cyclic:
        teams, share = league["payoff"]["teams"], league["payoff"]["points_share"]
        lines += [
            f"Alpha-rank: {league['alpha_rank']}.",
            "",
            "Points share of the row against the column:",
            "",
            "| | " + " | ".join(teams) + " |",
            "|---|" + "---|" * len(teams),
        ]
        for name, values in zip(teams, share):
            lines.append(f"| {name} | " + " | ".join(f"{v:.2f}" for v in values) + " |")
    return "\n".join(lines) + "\n"


def plot(league: dict, path: str | Path) -> None:
    """Ratings with their intervals, and the pairwise points share."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table = league["table"]
    names = [r["name"] for r in table]
    k = len(names)
    index = {n: i for i, n in enumerate(names)}
    share = np.zeros((k, k))
    count = np.zeros((k, k))
    for g in league["games"]:
        h, a = index[g["home"]], index[g["away"]]
        s = _points(g, league["win_by"])
        share[h, a] += s
        share[a, h] += 1.0 - s
        count[h, a] += 1
        count[a, h] += 1
    with np.errstate(invalid="ignore"):
        share = np.where(count > 0, share / np.maximum(count, 1), np.nan)
    fig, (ax1, ax2) = plt.subplots(
        1, 2, figsize=(12, 0.5 * k + 2.5), gridspec_kw={"width_ratios": [1, 1.1]}
    )
    y = np.arange(k)[::-1]
    rating = np.array([r["rating"] for r in table])
    err = np.array([[r["rating"] - r["rating_low"], r["rating_high"] - r["rating"]] for r in table])
    ax1.barh(y, rating, color="#4c72b0", alpha=0.8)
    ax1.errorbar(rating, y, xerr=err.T, fmt="none", ecolor="black", capsize=3)
    ax1.set_yticks(y, names)
    ax1.axvline(0, color="grey", lw=0.8)
    ax1.set_xlabel("Bradley-Terry rating (Elo scale), 95% bootstrap CI")
    ax1.set_title("League ratings")
    im = ax2.imshow(share, cmap="RdYlGn", vmin=0, vmax=1)
    ax2.set_xticks(range(k), names, rotation=45, ha="right")
    ax2.set_yticks(range(k), names)
    for i in range(k):
        for j in range(k):
            if not np.isnan(share[i, j]):
                ax2.text(j, i, f"{share[i, j]:.2f}", ha="center", va="center", fontsize=8)
    ax2.set_title("points share of row vs column")
    fig.colorbar(im, ax=ax2, fraction=0.046)
    seeds = league["seeds"]
    fig.suptitle(
        f"sos-soccer league: {league['games_played']} games, seeds {seeds[0]}..{seeds[-1]}, "
        f"both sides, won by {league['win_by']}"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="sos-league",
        description="Round robin among policies (bots, evolved:PATH, ppo:PATH, mappo:PATH), "
        "both sides, K seeds; writes league.md, league.json and league.png",
    )
    parser.add_argument(
        "participants", nargs="+", help="SPEC or NAME=SPEC: still, random, chase, evolved:PATH, "
        "ppo:PATH (an SB3 model), mappo:PATH (a MAPPO model)"
    )  # fmt: skip
    parser.add_argument("--seeds", type=int, default=10, help="seeds per pairing and side")
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--out", default="runs/league")
    parser.add_argument("--batch-size", type=int, default=256, help="games played at once")
    parser.add_argument("--bootstrap", type=int, default=1000, help="bootstrap resamples")
    parser.add_argument("--no-noise", action="store_true", help="no movement noise")
    parser.add_argument("--start-jitter", type=float, default=1.0, help="metres")
    parser.add_argument("--max-cycles", type=int, default=300)
    parser.add_argument(
        "--win-by",
        choices=WIN_BY,
        default="fitness",
        help="who wins a game: the higher fitness (the paper's rule, default) or more goals",
    )
    parser.add_argument(
        "--threads", type=int, default=INFERENCE_THREADS,
        help="torch threads for ppo: and mappo: participants (more helps only on idle "
        "cores: teams/threads.py)",
    )  # fmt: skip
    parser.add_argument(
        "--alpha-rank",
        action="store_true",
        help="also the payoff matrix and each team's alpha-rank mass (a non-transitive view)",
    )
    parser.add_argument(
        "--alpha", type=float, default=100.0, help="alpha-rank's selection intensity (> 0)"
    )
    parser.add_argument("--no-plot", action="store_true")
    parser.add_argument(
        "--force", action="store_true", help="replace an earlier league in --out"
    )  # fmt: skip
    return parser


def refuse_to_overwrite(out: Path, force: bool) -> None:
    """A ``ValueError`` when ``out`` holds a league already and ``force`` is not given,
    before any game is played."""
    if not force and (out / "league.json").exists():
        raise ValueError(
            f"{out} holds a league already: give another --out, or --force to replace it"
        )


@console.command("sos-league")
def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        refuse_to_overwrite(Path(args.out), args.force)
        participants = [parse_participant(p) for p in args.participants]
        require_models(spec for _, spec in participants)
        league = run_league(
            participants,
            seeds=args.seeds,
            first_seed=args.first_seed,
            batch_size=args.batch_size,
            bootstrap=args.bootstrap,
            win_by=args.win_by,
            alpha=args.alpha if args.alpha_rank else None,
            noise=not args.no_noise,
            start_jitter=args.start_jitter,
            max_cycles=args.max_cycles,
            threads=check_threads(args.threads),
        )
    except (ValueError, ImportError) as err:
        print(f"sos-league: {err}", file=sys.stderr)
        return 2
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        (out / "league.json").write_text(json.dumps(league, indent=2) + "\n")
        (out / "league.md").write_text(markdown(league))
    except OSError as err:
        # e.g. --out under a file, or a read-only folder: one line, not a traceback.
        where = err.filename or out
        print(f"sos-league: cannot write {where}: {err.strerror or err}", file=sys.stderr)
        return 2
    drew = False
    note = ""
    if not args.no_plot:
        try:
            plot(league, out / "league.png")
            drew = True
        except ImportError:
            # The table is the result; the picture is an extra (plain installs lack matplotlib).
            note = (
                f"no {out / 'league.png'}: drawing it needs matplotlib "
                "(pip install '.[plots]' in the sos-soccer checkout)"
            )
    print(markdown(league), end="")
    print(f"wrote {out / 'league.md'}, {out / 'league.json'}"
          + (f", {out / 'league.png'}" if drew else ""))  # fmt: skip
    if note:
        print(note)
    return 0


if __name__ == "__main__":
    sys.exit(main())

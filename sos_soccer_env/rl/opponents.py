"""Opponents that teach: a ladder of fixed teams, then prioritized fictitious self-play.

An RL learner that only ever meets one opponent learns to beat that one (or,
in plain self-play, chases its own tail). ``OpponentSchedule`` walks a ladder
of fixed opponents (bots, evolved champions, saved models) in order: each game
draws the current rung, and once the learner has won ``promote_at`` of its last
``window`` games against it, the next rung starts. After the last rung (or
from the start, with ``self_play``), every game draws from the whole pool, the
ladder's rungs plus frozen snapshots of the learner (``add_snapshot``), by
prioritized fictitious self-play (PFSP, Vinyals et al. 2019, AlphaStar): an
opponent the learner beats with rate ``p`` is drawn with weight ``(1 - p)^2``
plus a floor, so the games go where the learner still loses, and nothing it
has beaten is forgotten.

Win rates count a draw as half a win (running counts with one prior game at
0.5, so an opponent never met has ``p = 0.5``), by ``promote_by``: more goals, or
the paper's rule (the higher fitness). Each opponent's games won, drawn and lost
are kept by both rules whichever decides, so ``state()`` (run.json) and each
promotion report them side by side. The schedule is plain data apart from the
policies: ``state()`` gives its counts and stage for logs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: PFSP's weight floor: even a beaten opponent keeps being drawn now and then.
PFSP_FLOOR = 0.05
#: What decides a game for the schedule's records.
PROMOTE_BY = ("goals", "fitness")


@dataclass
class Opponent:
    """One member of the pool: a name for logs, the policy, its record."""

    name: str
    policy: Any
    games: int = 0
    points: float = 0.0  # wins + draws / 2
    recent: list[float] = field(default_factory=list)
    #: Games won, drawn, lost by goals, and by fitness (the paper's rule; games
    #: recorded without their fitness are not in it).
    by_goals: list[int] = field(default_factory=lambda: [0, 0, 0])
    by_fitness: list[int] = field(default_factory=lambda: [0, 0, 0])

    def win_rate(self) -> float:
        return (self.points + 0.5) / (self.games + 1)

    def results(self) -> dict[str, dict[str, int]]:
        """W/D/L by goals and by fitness, for logs."""
        return {rule: dict(zip(("won", "drawn", "lost"), wdl))
                for rule, wdl in (("by_goals", self.by_goals), ("by_fitness", self.by_fitness))}


class OpponentSchedule:
    """A ladder of fixed opponents, then PFSP over the ladder and the learner's snapshots.

    ``ladder``: ``(name, policy)`` pairs in order of strength. ``promote_at`` and
    ``window``: a rung is passed when the learner scored at least ``promote_at`` points
    (a win 1, a draw 0.5) per game over its last ``window`` games against it.
    ``self_play``: whether the last stage draws from the pool by PFSP (snapshots join
    with ``add_snapshot``); without it the last rung stays the opponent.
    ``max_snapshots``: snapshots kept (the oldest goes first; the ladder always stays).
    """

    def __init__(
        self,
        ladder: list[tuple[str, Any]],
        promote_at: float = 0.8,
        window: int = 100,
        self_play: bool = True,
        max_snapshots: int = 8,
        promote_by: str = "goals",
    ):
        if not ladder and not self_play:
            raise ValueError("the opponent schedule is empty: give a ladder or self_play")
        if not 0.0 < promote_at <= 1.0:
            raise ValueError(f"promote_at must be in (0, 1], got {promote_at!r}")
        if window < 1:
            raise ValueError(f"window must be >= 1, got {window!r}")
        if max_snapshots < 1:
            raise ValueError(f"max_snapshots must be >= 1, got {max_snapshots!r}")
        if promote_by not in PROMOTE_BY:
            raise ValueError(f"promote_by must be one of {PROMOTE_BY}, got {promote_by!r}")
        #: What a game's points count: "goals" (more goals wins) or "fitness" (the paper's
        #: rule, the evaluation's and the league's: the higher fitness wins).
        self.promote_by = promote_by
        self.ladder = [Opponent(name, policy) for name, policy in ladder]
        self.snapshots: list[Opponent] = []
        self.promote_at = promote_at
        self.window = window
        self.self_play = self_play
        self.max_snapshots = max_snapshots
        #: Index of the current rung; ``len(ladder)`` once the PFSP stage is reached.
        self.stage = 0
        self.promotions: list[dict[str, Any]] = []

    # -- the stage ---------------------------------------------------------------------

    @property
    def in_pool_stage(self) -> bool:
        return self.stage >= len(self.ladder)

    def stage_name(self) -> str:
        return "pfsp" if self.in_pool_stage else self.ladder[self.stage].name

    def pool(self) -> list[Opponent]:
        return self.ladder + self.snapshots

    # -- drawing and recording ---------------------------------------------------------

    def draw(self, rng: np.random.Generator) -> Opponent:
        """The opponent of the next game."""
        if not self.in_pool_stage:
            return self.ladder[self.stage]
        pool = self.pool()
        if not pool:
            raise ValueError("the self-play pool is empty: add_snapshot() a policy first")
        weights = np.array([pfsp_weight(o.win_rate()) for o in pool])
        return pool[int(rng.choice(len(pool), p=weights / weights.sum()))]

    def sample(self, rng: np.random.Generator):
        """The next game's policy (the ``OpponentPool`` interface)."""
        return self.draw(rng).policy

    def record(
        self, opponent: Opponent, goals_for: int, goals_against: int, steps: int = 0,
        fitness: tuple[float, float] | None = None,
    ):  # fmt: skip
        """Counts a finished game against ``opponent``; promotes past a rung once it
        is beaten often enough. ``steps`` (the learner's player-steps so far) goes to
        the promotion log; ``fitness`` (the learner's, the opponent's) decides the game
        when the schedule promotes by fitness."""
        ours, theirs = goals_for, goals_against
        if self.promote_by == "fitness":
            if fitness is None:
                raise ValueError("a schedule that promotes by fitness needs each game's fitness")
            ours, theirs = fitness
        points = 1.0 if ours > theirs else 0.5 if ours == theirs else 0.0
        opponent.by_goals[_outcome(goals_for, goals_against)] += 1
        if fitness is not None:
            opponent.by_fitness[_outcome(*fitness)] += 1
        opponent.games += 1
        opponent.points += points
        opponent.recent.append(points)
        del opponent.recent[: -self.window]
        if self.in_pool_stage or opponent is not self.ladder[self.stage]:
            return
        if self.stage == len(self.ladder) - 1 and not self.self_play:
            return  # no pool after the ladder: the last rung stays
        recent = opponent.recent
        if len(recent) >= self.window and sum(recent) / len(recent) >= self.promote_at:
            self.promotions.append(
                {"passed": opponent.name, "games": opponent.games, "steps": int(steps),
                 **opponent.results()}
            )  # fmt: skip
            self.stage += 1

    def add_snapshot(self, name: str, policy) -> None:
        """A frozen copy of the learner joins the pool (from the PFSP stage on it is drawn)."""
        self.snapshots.append(Opponent(name, policy))
        del self.snapshots[: -self.max_snapshots]

    def state(self) -> dict[str, Any]:
        """Stage and per-opponent record, for logs and run.json."""
        return {
            "stage": self.stage_name(),
            "promotions": list(self.promotions),
            "promote_by": self.promote_by,
            "opponents": {
                o.name: {"games": o.games, "win_rate": round(o.win_rate(), 4), **o.results()}
                for o in self.pool()
            },
        }


def _outcome(ours: float, theirs: float) -> int:
    """0 won, 1 drawn, 2 lost: the index into a W/D/L record."""
    return 0 if ours > theirs else 1 if ours == theirs else 2


def pfsp_weight(win_rate: float) -> float:
    """PFSP's "hard" weighting ``(1 - p)^2`` with a floor (``PFSP_FLOOR``)."""
    return (1.0 - win_rate) ** 2 + PFSP_FLOOR

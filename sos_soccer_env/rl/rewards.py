"""Named reward presets: the env options a learner trains on.

The paper's fitness is the evaluation (``sos-league``, the trainer); it is a
poor training signal for a gradient learner: strictly hierarchical (a goal is
worth 10^7 coverage points), so a team that does not yet score sees almost
nothing, and its kick term pays for any 10 kicks, a free plateau that PPO finds
first. Each preset is a dict of env options (``reward_mode``, ``fitness``,
``shaping``), so ``parallel_env(**reward_options("progress"))`` trains on it:

- ``paper``: the paper's fitness increment of each cycle over the goal weight
  (a goal is 1.0). What the learners are evaluated on, kept for comparison.
- ``zero_sum``: own minus the opponent's increment of a reweighted fitness
  (near ball 0.005 a sample, ball in the opponent half 0.01 a sample, goal 1;
  no coverage and no kick term). Zero-sum, so nothing is earned by a state
  both teams share, and kicking for its own sake earns nothing.
- ``progress``: +1 for a goal, -1 for a goal against,
  plus potential-based shaping (Ng, Harada and Russell 1999; the simulator's
  ``shaping`` options, ``rust/core/src/shaping.rs``) of the ball's progress
  towards the opponent goal (weight 1: the ball carried from the centre spot
  into the opponent goal earns 1; its return to the centre spot after the goal
  gives that back, so a goal nets +1), and of each player's own distance to
  the ball, paid to that player (weight 0.5: a player that runs 21 m to the
  ball earns 0.1). Shaping with the learner's own discount keeps its optimal
  policy (per-player potentials keep the Nash equilibria, Devlin and Kudenko
  2011), and a ball kicked forward and back again earns nothing. The ball
  progress term is zero-sum; the player term is not: with a team term only
  (the nearest player's distance) only one player's moves counted, and PPO
  scored no goal against ``still`` in 3 million player-steps.

- ``scoring`` (the baselines' default since 2026-12-17): ``progress`` with the
  ball progress at weight 0.2. The potential is not zeroed at the final whistle
  (below), so a game's shaping is ``phi(end) - phi(start)``: with weight 1 a
  ball left on the opponent goal line at the whistle earns about 1, what a goal
  nets (its +1 and the shaping it earned, less the shaping given back when the
  ball returns to the centre spot), so pushing the ball up and keeping it there
  pays as well as scoring. With 0.2 a goal is worth 5 such balls. Measured
  (docs/rl-baselines.md, section 5): IPPO trained with ``progress`` for 30
  minutes (162 million player-steps) won about 1 training game in 6 against
  ``still`` by goals (the rest drawn 0-0, won on fitness) and never passed it;
  with ``scoring`` the same run passed ``still`` at 19 million player-steps.

The shaping's discount is 1, not the learner's 0.99: the player potential is
never positive, and with the learner's own discount standing 30 m off the
ball would pay ``0.01 * |phi|`` a cycle, worth to a discounted learner exactly
what walking to the ball is worth, so the shaping would teach nothing
(measured: no goal against ``still`` in 6 million player-steps). With 1 every
metre forward is paid once, and the shaping of a game is ``phi(end) -
phi(start)``. ``reward_options(name, gamma=...)`` sets another discount.
"""

from __future__ import annotations

import copy
from typing import Any

REWARD_PRESETS: dict[str, dict[str, Any]] = {
    "paper": {"reward_mode": "fitness"},
    "zero_sum": {
        "reward_mode": "zero_sum",
        "fitness": {
            "coverage_weight": 0.0,
            "near_ball_weight": 0.005,
            "kick_weight": 0.0,
            "ball_towards_goal_weight": 0.01,
            "goal_weight": 1.0,
        },
    },
    "progress": {
        "reward_mode": "goals",
        "shaping": {"ball_progress": 1.0, "player_approach": 0.5, "gamma": 1.0},
    },
    "scoring": {
        "reward_mode": "goals",
        "shaping": {"ball_progress": 0.2, "player_approach": 0.5, "gamma": 1.0},
    },
}


def reward_options(name: str, gamma: float | None = None) -> dict[str, Any]:
    """The env options of preset ``name`` (a fresh dict), with the shaping's
    discount set to ``gamma`` when given (a preset without shaping ignores it)."""
    if name not in REWARD_PRESETS:
        raise ValueError(
            f"unknown reward preset {name!r}; allowed: {', '.join(REWARD_PRESETS)}"
        )
    options = copy.deepcopy(REWARD_PRESETS[name])
    if gamma is not None and "shaping" in options:
        options["shaping"]["gamma"] = float(gamma)
    return options

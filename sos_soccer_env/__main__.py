"""``python -m sos_soccer_env``: play one full match between two built-in bots.

python -m sos_soccer_env [--home chase] [--away still] [--seed 0] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from sos_soccer_env import BOTS, make_bot
from sos_soccer_env.envs.parallel import play_game


def play_match(home: str, away: str, seed: int, **options) -> dict:
    """Plays a whole game between two bots (the one game loop); returns the final info."""
    config = {k: v for k, v in options.items() if k in ("players_per_team", "field", "physics")}
    return play_game(make_bot(home, config=config), make_bot(away, config=config), seed, **options)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m sos_soccer_env", description=__doc__.splitlines()[0]
    )
    parser.add_argument(
        "--home", default="chase", choices=BOTS, help="bot playing home (default chase)"
    )
    parser.add_argument(
        "--away", default="random", choices=BOTS, help="bot playing away (default random)"
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--players", type=int, default=11, help="players per team (1..30)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    try:
        result = play_match(args.home, args.away, args.seed, players_per_team=args.players)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    elapsed = time.perf_counter() - start
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    s, f, g = result["score"], result["fitness"], result["guidelines"]
    print(
        f"{args.home} (home) {s['home']} : {s['away']} {args.away} (away)   "
        f"[{result['cycles']} cycles, seed {args.seed}, {elapsed:.2f} s]"
    )
    print(
        f"{'':10}{'fitness':>14}{'coverage':>10}{'near ball':>10}{'kicks':>7}{'out':>5}"
        f"{'towards goal':>13}{'goals':>6}"
    )
    for team in ("home", "away"):
        c = g[team]
        print(
            f"{team:10}{f[team]:>14,.0f}{c['coverage']:>10}{c['near_ball']:>10}{c['kicks']:>7}"
            f"{c['out_kicks']:>5}{c['ball_towards_goal']:>13}{c['goals']:>6}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())

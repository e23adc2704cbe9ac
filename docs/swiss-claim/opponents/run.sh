#!/bin/sh
# The rated arm with opponents (docs/swiss-claim.md, section 5): the chase
# preset with half of each generation's order from the in-population ranking
# (--swiss-weight 0.5), ranked by the Swiss system or by TrueSkill pairing,
# 3 seeds each, then every champion against chase on fresh seeds.
#   sh docs/swiss-claim/opponents/run.sh [OUT]        (default /tmp/rated-opp)
# Runs the installed sos-evolve and sos-league: $SOS_EVOLVE_BIN, else the ones
# on PATH, else the checkout's .venv/bin (the README's first command installs them).
set -e
OUT=${1:-/tmp/rated-opp}
ROOT=$(cd "$(dirname "$0")/../../.." && pwd)
DOCS=$ROOT/docs
VENV=$ROOT/.venv/bin
BIN=${SOS_EVOLVE_BIN:-$(command -v sos-evolve || echo "$VENV/sos-evolve")}
LEAGUE=$(command -v sos-league || echo "$VENV/sos-league")
PYTHON=$(dirname "$LEAGUE")/python
for f in "$BIN" "$LEAGUE" "$PYTHON"; do
  if [ ! -x "$f" ]; then
    echo "docs/swiss-claim/opponents/run.sh: no $f: run the README's first command, or set SOS_EVOLVE_BIN" >&2
    exit 2
  fi
done
for seed in 1 2 3; do
  for ranking in swiss trueskill; do
    "$BIN" train --preset chase --swiss-weight 0.5 --ranking $ranking --seed $seed \
      --generations 700 --threads 1 --out "$OUT/$ranking-s$seed" --force -q
  done
done
TEAMS=""
for seed in 1 2 3; do
  for ranking in swiss trueskill; do
    TEAMS="$TEAMS $ranking-s$seed=evolved:$OUT/$ranking-s$seed/champion.json"
  done
done
# 20 fresh seeds x both sides against chase and each other (noise on, 1 m jitter).
"$LEAGUE" chase $TEAMS --seeds 20 --first-seed 90000 --alpha-rank --out "$OUT/league"
# Each champion's points share against chase, and TrueSkill minus Swiss paired by seed
# (mean and 95% t interval over the 3 seeds, as in docs/swiss_claim_figures.py).
"$PYTHON" - "$DOCS" "$OUT/league/league.json" <<'PY'
import json, sys
sys.path.insert(0, sys.argv[1])
from swiss_claim_figures import fmt_ci, interval
league = json.load(open(sys.argv[2]))
teams, share = league["payoff"]["teams"], league["payoff"]["points_share"]
vs_chase = {t: share[teams.index(t)][teams.index("chase")] for t in teams if t != "chase"}
for ranking in ("swiss", "trueskill"):
    scores = [vs_chase[f"{ranking}-s{s}"] for s in (1, 2, 3)]
    print(f"{ranking}: against chase {scores}, mean {fmt_ci(interval(scores, (0, 1)), 2)}")
diff = [vs_chase[f"trueskill-s{s}"] - vs_chase[f"swiss-s{s}"] for s in (1, 2, 3)]
print(f"trueskill minus swiss against chase: {fmt_ci(interval(diff, (-1, 1)), 2)}")
head = [share[teams.index(f"trueskill-s{s}")][teams.index(f"swiss-s{s}")] for s in (1, 2, 3)]
print(f"trueskill against swiss of the same seed: {head}, mean {fmt_ci(interval(head, (0, 1)), 2)}")
PY

#!/usr/bin/env bash
# GA, CMA-ES and OpenAI-ES at equal games: the chase preset (each candidate
# plays chase 4 times a generation, noisy game, minimal start), population 20,
# GENERATIONS generations (20 x 4 = 80 selection games each), for each SEED;
# the champion meets the bot ladder every 10 generations (log.jsonl), which
# benchmarks/plot_strategies.py plots.
#   bash benchmarks/strategies.sh [OUT_DIR] [GENERATIONS] [SEED...]
# Runs the installed sos-evolve: $SOS_EVOLVE, else the one on PATH, else the
# checkout's .venv/bin/sos-evolve (the README's first command installs it).
set -euo pipefail
out=${1:-runs/strategies}
generations=${2:-300}
shift $(( $# < 2 ? $# : 2 ))
seeds=("${@:-1 2 3}")
bin=${SOS_EVOLVE:-$(command -v sos-evolve || echo "$(dirname "$0")/../.venv/bin/sos-evolve")}
if [ ! -x "$bin" ]; then
  echo "benchmarks/strategies.sh: no sos-evolve at $bin: run the README's first command, or set SOS_EVOLVE" >&2
  exit 2
fi
for seed in ${seeds[*]}; do
  for strategy in ga cmaes openai-es; do
    "$bin" train --preset chase --strategy "$strategy" --seed "$seed" \
      --generations "$generations" --threads 1 --quiet --force \
      --out "$out/$strategy-seed$seed"
  done
done
